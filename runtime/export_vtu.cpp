// VTK XML UnstructuredGrid writer (raw appended binary, UInt64 headers).
// Materials travel as FieldData (names + every parameter) so read_model can
// restore the table; per-tet parameters, when an operator set them, as CellData.
#include <cstring>
#include <functional>

#include "runtime/atomic_output.h"
#include "runtime/model_io.h"

namespace strata {
namespace {

struct Block {
    std::string xml_open;  // element text up to the offset attribute
    std::string xml_close;
    uint64_t bytes;
    std::function<void(AtomicOutput&)> write;
};

template <class T, class Get>
void stream(AtomicOutput& out, std::size_t n, Get&& get) {
    std::vector<T> buf;
    buf.reserve(8192);
    for (std::size_t i = 0; i < n; ++i) {
        buf.push_back(get(i));
        if (buf.size() == 8192) out.write(buf.data(), buf.size() * sizeof(T)), buf.clear();
    }
    if (!buf.empty()) out.write(buf.data(), buf.size() * sizeof(T));
}

std::string attr(const char* type, const std::string& name, int comps, const char* extra = "") {
    std::string s = std::string("<DataArray type=\"") + type + "\" Name=\"" + name + "\"";
    if (comps > 1) s += " NumberOfComponents=\"" + std::to_string(comps) + "\"";
    return s + extra + " format=\"appended\" offset=\"";
}

}  // namespace

void write_vtu(const TetModel& m, const std::string& path) {
    const std::size_t nt = m.tets.size(), nv = m.positions.size();
    const auto& mats = m.materials.all();
    const std::size_t nm = mats.size();
    std::vector<Block> field, point, cell, pts, cells;

    std::string names;
    for (const auto& mt : mats) names += mt.name, names.push_back('\0');
    const std::string tuples = " NumberOfTuples=\"" + std::to_string(nm) + "\"";
    field.push_back({"<Array type=\"String\" Name=\"material_names\"" + tuples + " format=\"appended\" offset=\"", "\"/>",
                     names.size(), [names](AtomicOutput& o) { o.write(names.data(), names.size()); }});
    field.push_back({attr("Float64", "material_color", 3, tuples.c_str()), "\"/>", nm * 24, [&mats](AtomicOutput& o) {
                         stream<double>(o, mats.size() * 3, [&](std::size_t i) { return mats[i / 3].color[i % 3]; });
                     }});
    auto scalar = [&](const char* name, double Material::*f) {
        field.push_back({attr("Float64", name, 1, tuples.c_str()), "\"/>", nm * 8, [&mats, f](AtomicOutput& o) {
                             stream<double>(o, mats.size(), [&](std::size_t i) { return mats[i].*f; });
                         }});
    };
    scalar("material_density", &Material::density);
    scalar("material_youngs_modulus", &Material::youngs_modulus);
    scalar("material_poisson_ratio", &Material::poisson_ratio);
    scalar("material_toughness", &Material::toughness);
    scalar("material_shininess", &Material::shininess);

    if (m.colors.size() == nv)
        point.push_back({attr("Float32", "color", 3), "\"/>", nv * 12,
                         [&m](AtomicOutput& o) { o.write(m.colors.data(), m.colors.size() * sizeof(Color3)); }});
    cell.push_back({attr("Int32", "material", 1), "\"/>", nt * 4,
                    [&m](AtomicOutput& o) { stream<int32_t>(o, m.tets.size(), [&](std::size_t t) { return m.tet_material[t]; }); }});
    if (m.tet_params.size() == nt && nt > 0) {
        auto param = [&](const char* name, float TetParams::*f) {
            cell.push_back({attr("Float32", name, 1), "\"/>", nt * 4, [&m, f](AtomicOutput& o) {
                                stream<float>(o, m.tets.size(), [&](std::size_t t) { return m.tet_params[t].*f; });
                            }});
        };
        param("density", &TetParams::density);
        param("youngs_modulus", &TetParams::youngs_modulus);
        param("poisson_ratio", &TetParams::poisson_ratio);
        param("toughness", &TetParams::toughness);
    }
    pts.push_back({attr("Float64", "Points", 3), "\"/>", nv * 24,
                   [&m](AtomicOutput& o) { o.write(m.positions.data(), m.positions.size() * sizeof(Vec3)); }});
    cells.push_back({attr("Int64", "connectivity", 1), "\"/>", nt * 32, [&m](AtomicOutput& o) {
                         stream<int64_t>(o, m.tets.size() * 4, [&](std::size_t i) { return int64_t(m.tets[i / 4][i % 4]); });
                     }});
    cells.push_back({attr("Int64", "offsets", 1), "\"/>", nt * 8, [&m](AtomicOutput& o) {
                         stream<int64_t>(o, m.tets.size(), [&](std::size_t t) { return int64_t(4 * (t + 1)); });
                     }});
    cells.push_back({attr("UInt8", "types", 1), "\"/>", nt, [&m](AtomicOutput& o) {
                         stream<uint8_t>(o, m.tets.size(), [](std::size_t) { return uint8_t(10); });  // VTK_TETRA
                     }});

    AtomicOutput out(path);
    uint64_t offset = 0;
    std::vector<Block*> order;
    auto section = [&](const char* open, std::vector<Block>& blocks, const char* close, const char* indent) {
        out << open;
        for (Block& b : blocks) {
            out << indent << b.xml_open << static_cast<unsigned long>(offset) << b.xml_close << "\n";
            offset += 8 + b.bytes;
            order.push_back(&b);
        }
        out << close;
    };
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
           "  <UnstructuredGrid>\n";
    section("    <FieldData>\n", field, "    </FieldData>\n", "      ");
    out << "    <Piece NumberOfPoints=\"" << static_cast<unsigned long>(nv) << "\" NumberOfCells=\""
        << static_cast<unsigned long>(nt) << "\">\n";
    section("      <PointData>\n", point, "      </PointData>\n", "        ");
    section("      <CellData>\n", cell, "      </CellData>\n", "        ");
    section("      <Points>\n", pts, "      </Points>\n", "        ");
    section("      <Cells>\n", cells, "      </Cells>\n", "        ");
    out << "    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";
    for (Block* b : order) {
        uint64_t n = b->bytes;
        out.write(&n, 8);
        b->write(out);
    }
    out << "\n  </AppendedData>\n</VTKFile>\n";
    out.commit();
}

}  // namespace strata
