// read_model: VTK XML UnstructuredGrid reader for tetrahedral models.
// Handles what write_vtu writes and what VTK writes with raw appended data
// (optionally zlib-compressed) or inline ascii data, UInt32 or UInt64
// headers, little endian. Base64 encodings are refused with a hint.
#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "runtime/errors.h"
#include "runtime/model_io.h"

namespace strata {
namespace {

struct ArrayDesc {
    std::string section;  // FieldData, PointData, CellData, Points, Cells
    std::map<std::string, std::string> attr;
    std::string ascii;    // inline text for format="ascii"
};

class VtuReader {
public:
    VtuReader(std::string path) : path_(std::move(path)) {}
    TetModel read();

private:
    [[noreturn]] void bad(const std::string& what) const {
        throw RuntimeError(ErrorKind::BadInput, "'" + path_ + "': " + what);
    }
    void parse_xml();
    std::string bytes_of(const ArrayDesc& a) const;
    std::vector<double> numbers(const ArrayDesc& a) const;
    std::vector<std::string> strings(const ArrayDesc& a) const;
    const ArrayDesc* find(const std::string& section, const std::string& name) const {
        for (const auto& a : arrays_)
            if (a.section == section && a.attr.count("Name") && a.attr.at("Name") == name) return &a;
        return nullptr;
    }
    std::size_t header_size() const { return header64_ ? 8 : 4; }
    uint64_t header_at(std::size_t pos) const {
        if (pos + header_size() > data_.size()) bad("appended data ends early");
        if (header64_) {
            uint64_t v;
            std::memcpy(&v, data_.data() + pos, 8);
            return v;
        }
        uint32_t v;
        std::memcpy(&v, data_.data() + pos, 4);
        return v;
    }

    std::string path_;
    std::string data_;            // whole file
    std::size_t appended_ = std::string::npos;  // offset of the byte after '_'
    bool header64_ = false, zlib_ = false, raw_ = true;
    std::vector<ArrayDesc> arrays_;
    std::size_t npoints_ = 0, ncells_ = 0;
};

std::map<std::string, std::string> parse_attrs(const std::string& tag) {
    std::map<std::string, std::string> a;
    std::size_t i = 0;
    while (i < tag.size()) {
        std::size_t eq = tag.find('=', i);
        if (eq == std::string::npos) break;
        std::size_t ks = tag.find_last_of(" \t\r\n", eq - 1);
        std::string key = tag.substr(ks == std::string::npos ? 0 : ks + 1, eq - (ks == std::string::npos ? 0 : ks + 1));
        while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
        std::size_t q = tag.find_first_of("\"'", eq);
        if (q == std::string::npos) break;
        std::size_t qe = tag.find(tag[q], q + 1);
        if (qe == std::string::npos) break;
        a[key] = tag.substr(q + 1, qe - q - 1);
        i = qe + 1;
    }
    return a;
}

void VtuReader::parse_xml() {
    std::size_t end_xml = data_.find("<AppendedData");
    std::size_t limit = end_xml == std::string::npos ? data_.size() : end_xml;
    std::vector<std::string> stack;
    std::size_t i = 0;
    bool saw_grid = false;
    while (true) {
        std::size_t lt = data_.find('<', i);
        if (lt == std::string::npos || lt >= limit) break;
        std::size_t gt = data_.find('>', lt);
        if (gt == std::string::npos) bad("unterminated XML tag");
        std::string tag = data_.substr(lt + 1, gt - lt - 1);
        i = gt + 1;
        if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
        bool closing = tag[0] == '/';
        bool self_closing = tag.back() == '/';
        std::string name = tag.substr(closing ? 1 : 0, tag.find_first_of(" \t\r\n/", closing ? 1 : 0) - (closing ? 1 : 0));
        if (closing) {
            if (!stack.empty()) stack.pop_back();
            continue;
        }
        auto attrs = parse_attrs(tag);
        if (name == "VTKFile") {
            if (attrs["type"] != "UnstructuredGrid")
                bad("not an UnstructuredGrid file (type '" + attrs["type"] + "')");
            if (attrs.count("byte_order") && attrs["byte_order"] != "LittleEndian") bad("big-endian files are not supported");
            header64_ = attrs["header_type"] == "UInt64";
            if (attrs.count("compressor")) {
                if (attrs["compressor"] != "vtkZLibDataCompressor")
                    bad("compressor '" + attrs["compressor"] + "' is not supported (use zlib or none)");
                zlib_ = true;
            }
        } else if (name == "UnstructuredGrid") {
            saw_grid = true;
        } else if (name == "Piece") {
            if (npoints_ || ncells_) bad("files with more than one Piece are not supported");
            npoints_ = std::stoull(attrs.count("NumberOfPoints") ? attrs["NumberOfPoints"] : "0");
            ncells_ = std::stoull(attrs.count("NumberOfCells") ? attrs["NumberOfCells"] : "0");
        } else if (name == "DataArray" || name == "Array") {
            ArrayDesc a;
            a.section = stack.empty() ? "" : stack.back();
            a.attr = attrs;
            if (!self_closing && attrs["format"] == "ascii") {
                std::size_t close = data_.find("</", i);
                a.ascii = data_.substr(i, close - i);
            }
            if (attrs["format"] == "binary") bad("inline base64 data is not supported; write raw appended data");
            arrays_.push_back(std::move(a));
        }
        if (!self_closing) stack.push_back(name);
    }
    if (!saw_grid) bad("no <UnstructuredGrid> element (not a VTK XML file?)");
    if (end_xml != std::string::npos) {
        std::size_t gt = data_.find('>', end_xml);
        auto attrs = parse_attrs(data_.substr(end_xml, gt - end_xml));
        if (attrs["encoding"] != "raw") bad("base64 appended data is not supported; write raw appended data");
        std::size_t us = data_.find('_', gt);
        if (us == std::string::npos) bad("appended data has no '_' marker");
        appended_ = us + 1;
    }
}

std::string VtuReader::bytes_of(const ArrayDesc& a) const {
    auto it = a.attr.find("offset");
    if (it == a.attr.end() || appended_ == std::string::npos) bad("array '" + a.attr.at("Name") + "' has no data");
    std::size_t pos = appended_ + std::stoull(it->second);
    if (!zlib_) {
        uint64_t n = header_at(pos);
        pos += header_size();
        if (pos + n > data_.size()) bad("appended data ends early");
        return data_.substr(pos, n);
    }
    uint64_t nblocks = header_at(pos), block = header_at(pos + header_size()), last = header_at(pos + 2 * header_size());
    std::vector<uint64_t> csize(nblocks);
    for (uint64_t b = 0; b < nblocks; ++b) csize[b] = header_at(pos + (3 + b) * header_size());
    pos += (3 + nblocks) * header_size();
    std::string out;
    for (uint64_t b = 0; b < nblocks; ++b) {
        uLongf n = static_cast<uLongf>((b + 1 == nblocks && last) ? last : block);
        std::size_t o = out.size();
        out.resize(o + n);
        if (pos + csize[b] > data_.size()) bad("compressed data ends early");
        if (uncompress(reinterpret_cast<Bytef*>(&out[o]), &n, reinterpret_cast<const Bytef*>(data_.data() + pos),
                       static_cast<uLong>(csize[b])) != Z_OK)
            bad("corrupt compressed data");
        out.resize(o + n);
        pos += csize[b];
    }
    return out;
}

std::vector<double> VtuReader::numbers(const ArrayDesc& a) const {
    const std::string type = a.attr.count("type") ? a.attr.at("type") : "";
    std::vector<double> v;
    if (a.attr.count("format") && a.attr.at("format") == "ascii") {
        std::istringstream in(a.ascii);
        double x;
        while (in >> x) v.push_back(x);
        return v;
    }
    std::string b = bytes_of(a);
    auto conv = [&](auto tag) {
        using T = decltype(tag);
        std::size_t n = b.size() / sizeof(T);
        v.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            T x;
            std::memcpy(&x, b.data() + i * sizeof(T), sizeof(T));
            v[i] = static_cast<double>(x);
        }
    };
    if (type == "Float64") conv(double{});
    else if (type == "Float32") conv(float{});
    else if (type == "Int64") conv(int64_t{});
    else if (type == "UInt64") conv(uint64_t{});
    else if (type == "Int32") conv(int32_t{});
    else if (type == "UInt32") conv(uint32_t{});
    else if (type == "Int16") conv(int16_t{});
    else if (type == "UInt16") conv(uint16_t{});
    else if (type == "Int8") conv(int8_t{});
    else if (type == "UInt8") conv(uint8_t{});
    else bad("array type '" + type + "' is not supported");
    return v;
}

std::vector<std::string> VtuReader::strings(const ArrayDesc& a) const {
    std::string b;
    if (a.attr.count("format") && a.attr.at("format") == "ascii") {
        std::istringstream in(a.ascii);
        int c;
        while (in >> c) b.push_back(static_cast<char>(c));
    } else {
        b = bytes_of(a);
    }
    std::vector<std::string> out;
    std::string cur;
    for (char c : b) {
        if (c == '\0') out.push_back(cur), cur.clear();
        else cur.push_back(c);
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
}

TetModel VtuReader::read() {
    {
        std::ifstream in(path_, std::ios::binary);
        if (!in) throw RuntimeError(ErrorKind::MissingInput, "cannot open '" + path_ + "': " + std::strerror(errno));
        std::ostringstream ss;
        ss << in.rdbuf();
        data_ = ss.str();
        if (in.bad()) throw RuntimeError(ErrorKind::Io, "cannot read '" + path_ + "'");
    }
    parse_xml();
    TetModel m;
    const ArrayDesc* pts = nullptr;
    for (const auto& a : arrays_)
        if (a.section == "Points") pts = &a;
    if (!pts && npoints_) bad("no point coordinates");
    if (pts) {
        auto p = numbers(*pts);
        if (p.size() != npoints_ * 3) bad("point array holds " + std::to_string(p.size()) + " values, expected " +
                                          std::to_string(npoints_ * 3));
        m.positions.resize(npoints_);
        for (std::size_t i = 0; i < npoints_; ++i) m.positions[i] = {p[3 * i], p[3 * i + 1], p[3 * i + 2]};
    }
    const ArrayDesc *conn = find("Cells", "connectivity"), *offs = find("Cells", "offsets"), *types = find("Cells", "types");
    if (ncells_ && (!conn || !offs || !types)) bad("cells need connectivity, offsets and types arrays");
    if (ncells_) {
        auto c = numbers(*conn), o = numbers(*offs), t = numbers(*types);
        if (o.size() != ncells_ || t.size() != ncells_) bad("cell arrays do not match NumberOfCells");
        m.tets.resize(ncells_);
        std::size_t start = 0;
        for (std::size_t i = 0; i < ncells_; ++i) {
            if (t[i] != 10) bad("cell " + std::to_string(i) + " is not a tetrahedron (VTK type " + std::to_string(int(t[i])) + ")");
            std::size_t end = static_cast<std::size_t>(o[i]);
            if (end != start + 4 || end > c.size()) bad("cell " + std::to_string(i) + " does not have four points");
            for (int k = 0; k < 4; ++k) {
                double v = c[start + k];
                if (v < 0 || v >= static_cast<double>(npoints_)) bad("cell " + std::to_string(i) + " names a missing point");
                m.tets[i][k] = static_cast<int32_t>(v);
            }
            start = end;
            // keep the model's invariant: positive orientation
            if (m.tet_volume(static_cast<int32_t>(i)) < 0) std::swap(m.tets[i][2], m.tets[i][3]);
        }
    }
    // materials
    std::vector<std::string> names;
    if (const ArrayDesc* a = find("FieldData", "material_names")) names = strings(*a);
    std::vector<double> mat;
    if (const ArrayDesc* a = find("CellData", "material")) mat = numbers(*a);
    int max_id = -1;
    for (double x : mat) max_id = std::max(max_id, static_cast<int>(x));
    if (!mat.empty() && mat.size() != ncells_) bad("CellData 'material' does not have one value per cell");
    if (names.empty()) {
        for (int i = 0; i <= std::max(max_id, 0); ++i) names.push_back(i == 0 && max_id <= 0 ? "default" : "material_" + std::to_string(i));
    }
    if (max_id >= static_cast<int>(names.size())) bad("material id " + std::to_string(max_id) + " has no name");
    auto param = [&](const char* name, int comps) {
        std::vector<double> v;
        if (const ArrayDesc* a = find("FieldData", name)) v = numbers(*a);
        if (v.size() != names.size() * comps) v.clear();
        return v;
    };
    auto color = param("material_color", 3), dens = param("material_density", 1), young = param("material_youngs_modulus", 1),
         pois = param("material_poisson_ratio", 1), tough = param("material_toughness", 1), shine = param("material_shininess", 1);
    for (std::size_t i = 0; i < names.size(); ++i) {
        Material mt;
        mt.name = names[i];
        if (!color.empty()) mt.color = {color[3 * i], color[3 * i + 1], color[3 * i + 2]};
        if (!dens.empty()) mt.density = dens[i];
        if (!young.empty()) mt.youngs_modulus = young[i];
        if (!pois.empty()) mt.poisson_ratio = pois[i];
        if (!tough.empty()) mt.toughness = tough[i];
        if (!shine.empty()) mt.shininess = shine[i];
        MaterialId id = m.materials.add(mt);
        if (id != static_cast<MaterialId>(i)) bad("material name '" + mt.name + "' appears twice");
    }
    m.tet_material.assign(ncells_, 0);
    for (std::size_t i = 0; i < mat.size(); ++i) {
        if (mat[i] < 0) bad("cell " + std::to_string(i) + " has a negative material id");
        m.tet_material[i] = static_cast<MaterialId>(mat[i]);
    }
    // per-tet parameters
    const ArrayDesc *pd = find("CellData", "density"), *py = find("CellData", "youngs_modulus"),
                    *pp = find("CellData", "poisson_ratio"), *pt = find("CellData", "toughness");
    if (pd && py && pp && pt && ncells_) {
        auto d = numbers(*pd), y = numbers(*py), p = numbers(*pp), t = numbers(*pt);
        if (d.size() == ncells_ && y.size() == ncells_ && p.size() == ncells_ && t.size() == ncells_) {
            m.tet_params.resize(ncells_);
            for (std::size_t i = 0; i < ncells_; ++i)
                m.tet_params[i] = {static_cast<float>(d[i]), static_cast<float>(y[i]), static_cast<float>(p[i]),
                                   static_cast<float>(t[i])};
        }
    }
    if (const ArrayDesc* a = find("PointData", "color")) {
        auto c = numbers(*a);
        if (c.size() == npoints_ * 3) {
            m.colors.resize(npoints_);
            for (std::size_t i = 0; i < npoints_; ++i)
                m.colors[i] = {static_cast<float>(c[3 * i]), static_cast<float>(c[3 * i + 1]), static_cast<float>(c[3 * i + 2])};
        }
    }
    if (m.colors.size() != m.positions.size()) m.set_default_colors();
    m.rebuild_adjacency();
    return m;
}

}  // namespace

TetModel read_model(const std::string& path) {
    std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
    for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (ext != ".vtu")
        throw RuntimeError(ErrorKind::BadInput, "cannot load '" + path + "': models are read from .vtu files");
    return VtuReader(path).read();
}

}  // namespace strata
