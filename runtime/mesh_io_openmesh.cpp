// Mesh reading through OpenMesh's format readers. We feed them our own
// importer, which records an indexed soup: OpenMesh's ImporterT would build a
// half-edge mesh and silently split non-manifold faces off, hiding exactly
// the defects the inside test has to know about.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>

#include "runtime/errors.h"
#include "runtime/mesh_io.h"

namespace strata {
namespace {

namespace OM = OpenMesh;

// The kernel is only a property store: PLY custom properties (quality) are
// written into it by vertex handle, so it gets one vertex per vertex read.
using PropertyMesh = OM::PolyMesh_ArrayKernelT<>;

class SoupImporter : public OM::IO::BaseImporter {
public:
    TriangleMesh mesh;
    PropertyMesh props;
    std::vector<char> has_color;  // per vertex
    std::string error;             // first structural problem seen

    OM::VertexHandle add_vertex(const OM::Vec3f& p) override { return add_vertex(OM::Vec3d(p[0], p[1], p[2])); }
    OM::VertexHandle add_vertex(const OM::Vec3d& p) override {
        mesh.vertices.push_back({p[0], p[1], p[2]});
        has_color.push_back(0);
        props.new_vertex();
        return OM::VertexHandle(static_cast<int>(mesh.vertices.size()) - 1);
    }
    OM::VertexHandle add_vertex() override { return add_vertex(OM::Vec3d(0, 0, 0)); }
    OM::HalfedgeHandle add_edge(OM::VertexHandle, OM::VertexHandle) override { return OM::HalfedgeHandle(); }
    OM::FaceHandle add_face(const VHandles& idx) override {
        if (idx.size() < 3) return OM::FaceHandle();
        for (auto vh : idx)
            if (vh.idx() < 0 || vh.idx() >= static_cast<int>(mesh.vertices.size())) {
                if (error.empty())
                    error = "face " + std::to_string(faces_) + " refers to vertex " + std::to_string(vh.idx()) +
                            " but only " + std::to_string(mesh.vertices.size()) + " vertices were read";
                return OM::FaceHandle();
            }
        // Fan-triangulate polygons (OBJ/OFF/PLY may hold quads and n-gons).
        for (std::size_t k = 1; k + 1 < idx.size(); ++k)
            mesh.triangles.push_back({idx[0].idx(), idx[k].idx(), idx[k + 1].idx()});
        return OM::FaceHandle(faces_++);
    }
    OM::FaceHandle add_face(OM::HalfedgeHandle) override { return OM::FaceHandle(); }
    void add_face_texcoords(OM::FaceHandle, OM::VertexHandle, const std::vector<OM::Vec2f>&) override {}
    void add_face_texcoords(OM::FaceHandle, OM::VertexHandle, const std::vector<OM::Vec3f>&) override {}
    void set_face_texindex(OM::FaceHandle, int) override {}
    void set_point(OM::VertexHandle vh, const OM::Vec3f& p) override {
        if (valid(vh)) mesh.vertices[vh.idx()] = {p[0], p[1], p[2]};
    }
    void set_halfedge(OM::VertexHandle, OM::HalfedgeHandle) override {}
    void set_normal(OM::VertexHandle, const OM::Vec3f&) override {}
    void set_normal(OM::VertexHandle, const OM::Vec3d&) override {}
    void set_color(OM::VertexHandle vh, const OM::Vec3uc& c) override { color(vh, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0); }
    void set_color(OM::VertexHandle vh, const OM::Vec4uc& c) override { color(vh, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0); }
    void set_color(OM::VertexHandle vh, const OM::Vec3f& c) override { color(vh, c[0], c[1], c[2]); }
    void set_color(OM::VertexHandle vh, const OM::Vec4f& c) override { color(vh, c[0], c[1], c[2]); }
    void set_texcoord(OM::VertexHandle, const OM::Vec2f&) override {}
    void set_status(OM::VertexHandle, const OM::Attributes::StatusInfo&) override {}
    void set_next(OM::HalfedgeHandle, OM::HalfedgeHandle) override {}
    void set_face(OM::HalfedgeHandle, OM::FaceHandle) override {}
    void request_face_texcoords2D() override {}
    void set_texcoord(OM::HalfedgeHandle, const OM::Vec2f&) override {}
    void set_texcoord(OM::VertexHandle, const OM::Vec3f&) override {}
    void set_texcoord(OM::HalfedgeHandle, const OM::Vec3f&) override {}
    void set_status(OM::HalfedgeHandle, const OM::Attributes::StatusInfo&) override {}
    void set_color(OM::EdgeHandle, const OM::Vec3uc&) override {}
    void set_color(OM::EdgeHandle, const OM::Vec4uc&) override {}
    void set_color(OM::EdgeHandle, const OM::Vec3f&) override {}
    void set_color(OM::EdgeHandle, const OM::Vec4f&) override {}
    void set_status(OM::EdgeHandle, const OM::Attributes::StatusInfo&) override {}
    void set_normal(OM::FaceHandle, const OM::Vec3f&) override {}
    void set_normal(OM::FaceHandle, const OM::Vec3d&) override {}
    void set_color(OM::FaceHandle, const OM::Vec3uc&) override {}
    void set_color(OM::FaceHandle, const OM::Vec4uc&) override {}
    void set_color(OM::FaceHandle, const OM::Vec3f&) override {}
    void set_color(OM::FaceHandle, const OM::Vec4f&) override {}
    void set_status(OM::FaceHandle, const OM::Attributes::StatusInfo&) override {}
    void add_texture_information(int, std::string) override {}
    OM::BaseKernel* kernel() override { return &props; }
    bool is_triangle_mesh() const override { return false; }
    void reserve(unsigned nv, unsigned, unsigned nf) override {
        mesh.vertices.reserve(nv);
        mesh.triangles.reserve(nf);
    }
    std::size_t n_vertices() const override { return mesh.vertices.size(); }
    std::size_t n_faces() const override { return static_cast<std::size_t>(faces_); }
    std::size_t n_edges() const override { return 0; }

    // Copies a scalar per-vertex custom property named `name` into quality.
    template <typename T>
    bool take_quality(const std::string& name) {
        OM::VPropHandleT<T> h;
        if (!props.get_property_handle(h, name)) return false;
        mesh.quality.resize(mesh.vertices.size());
        for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
            mesh.quality[i] = static_cast<double>(props.property(h, OM::VertexHandle(static_cast<int>(i))));
        return true;
    }

private:
    bool valid(OM::VertexHandle vh) const { return vh.idx() >= 0 && vh.idx() < static_cast<int>(mesh.vertices.size()); }
    void color(OM::VertexHandle vh, double r, double g, double b) {
        if (!valid(vh)) return;
        if (mesh.colors.size() < mesh.vertices.size()) mesh.colors.resize(mesh.vertices.size(), Vec3{1, 1, 1});
        mesh.colors[vh.idx()] = {r, g, b};
        has_color[vh.idx()] = 1;
    }
    int faces_ = 0;
};

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

// OpenMesh's text readers skip vertex lines they cannot parse (e.g. "v nan 0 0"),
// which would silently shift every later index. Count OBJ vertex lines ourselves.
std::size_t count_obj_vertex_lines(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    std::size_t n = 0;
    while (std::getline(in, line)) {
        std::size_t i = line.find_first_not_of(" \t");
        if (i != std::string::npos && line.compare(i, 2, "v ") == 0) ++n;
        else if (i != std::string::npos && line.compare(i, 2, "v\t") == 0) ++n;
    }
    return n;
}

// OpenMesh's STL reader welds equal corners through an ordered map, where a
// NaN compares equal to anything and vanishes; check the raw facets first.
void check_stl_coordinates(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto fail = [&](std::size_t facet, int corner, const double c[3]) {
        std::ostringstream s;
        s << path << ": facet " << facet << " vertex " << corner << " has a non-finite coordinate (" << c[0] << ", "
          << c[1] << ", " << c[2] << ")";
        throw RuntimeError(ErrorKind::BadInput, s.str());
    };
    if (bytes.size() >= 84) {
        std::uint32_t n = 0;
        std::memcpy(&n, bytes.data() + 80, 4);
        if (bytes.size() == 84 + 50 * static_cast<std::size_t>(n)) {  // binary STL (the size is exact)
            for (std::size_t f = 0; f < n; ++f)
                for (int c = 0; c < 3; ++c) {
                    float v[3];
                    std::memcpy(v, bytes.data() + 84 + 50 * f + 12 + 12 * c, 12);
                    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
                        const double d[3] = {v[0], v[1], v[2]};
                        fail(f, c, d);
                    }
                }
            return;
        }
    }
    std::istringstream text(bytes);
    std::string word;
    std::size_t corner = 0;
    while (text >> word) {
        if (word != "vertex") continue;
        std::string tok[3];
        text >> tok[0] >> tok[1] >> tok[2];
        double d[3];
        for (int k = 0; k < 3; ++k) d[k] = std::strtod(tok[k].c_str(), nullptr);
        if (!std::isfinite(d[0]) || !std::isfinite(d[1]) || !std::isfinite(d[2])) fail(corner / 3, corner % 3, d);
        ++corner;
    }
}

// OpenMesh reports through its own omerr stream; route it into a string
// for the error message instead of letting it spill onto stderr.
class CaptureOpenMeshErrors {
public:
    CaptureOpenMeshErrors() {
        ::omerr().disconnect(std::cerr);
        ::omerr().connect(text_);
        ::omlog().disable();
        ::omout().disable();
    }
    ~CaptureOpenMeshErrors() {
        ::omerr().flush();
        ::omerr().disconnect(text_);
        ::omerr().connect(std::cerr);
        ::omlog().enable();
        ::omout().enable();
    }
    std::string text() {
        ::omerr().flush();
        std::string s = text_.str();
        while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
        for (char& c : s)
            if (c == '\n') c = ';';
        return s;
    }

private:
    std::ostringstream text_;
};

std::mutex openmesh_io_mutex;  // OpenMesh's IOManager and omerr are global

}  // namespace

TriangleMesh read_mesh(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec))
        throw RuntimeError(ErrorKind::MissingInput, path + ": no such file");
    if (fs::is_directory(path, ec))
        throw RuntimeError(ErrorKind::MissingInput, path + ": is a directory, not a mesh file");
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw RuntimeError(ErrorKind::MissingInput, path + ": cannot open the file for reading");
    }
    const std::string ext = lower_extension(path);
    if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
        throw RuntimeError(ErrorKind::BadInput, path + ": unsupported mesh format '" + ext +
                                                    "' (expected .obj, .off, .ply or .stl)");
    if (fs::file_size(path, ec) == 0) throw RuntimeError(ErrorKind::BadInput, path + ": the file is empty");

    if (ext == ".stl") check_stl_coordinates(path);

    SoupImporter importer;
    std::string om_errors;
    bool ok = false;
    {
        std::lock_guard<std::mutex> lock(openmesh_io_mutex);
        CaptureOpenMeshErrors capture;
        OM::IO::Options opt = OM::IO::Options::VertexColor | OM::IO::Options::Custom;
        try {
            ok = OM::IO::IOManager().read(path, importer, opt);
        } catch (const std::exception& e) {
            om_errors = e.what();
            ok = false;
        }
        if (om_errors.empty()) om_errors = capture.text();
        if (ok) {
            bool any_color = std::any_of(importer.has_color.begin(), importer.has_color.end(), [](char c) { return c; });
            if (!any_color) importer.mesh.colors.clear();
            for (const char* name : {"quality", "confidence"}) {
                if (importer.take_quality<float>(name) || importer.take_quality<double>(name) ||
                    importer.take_quality<unsigned char>(name) || importer.take_quality<int>(name) ||
                    importer.take_quality<unsigned int>(name) || importer.take_quality<short>(name) ||
                    importer.take_quality<unsigned short>(name) || importer.take_quality<signed char>(name))
                    break;
            }
        }
    }
    if (!ok) {
        std::string msg = path + ": could not read the " + ext.substr(1) + " file";
        if (!om_errors.empty()) msg += " (" + om_errors + ")";
        throw RuntimeError(ErrorKind::BadInput, msg);
    }
    if (!importer.error.empty()) throw RuntimeError(ErrorKind::BadInput, path + ": " + importer.error);
    if (ext == ".obj") {
        std::size_t lines = count_obj_vertex_lines(path);
        if (lines != importer.mesh.vertices.size())
            throw RuntimeError(ErrorKind::BadInput,
                               path + ": " + std::to_string(lines - std::min(lines, importer.mesh.vertices.size())) +
                                   " vertex line(s) could not be parsed (non-numeric or non-finite coordinates?)");
    }
    validate_mesh(importer.mesh, path);
    return std::move(importer.mesh);
}

}  // namespace strata
