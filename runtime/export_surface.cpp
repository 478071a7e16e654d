// Surface writers: OBJ (with `v x y z r g b` vertex colours) and binary PLY
// with uchar colours, for the visible boundary and the material surfaces.
#include <cmath>
#include <filesystem>
#include <system_error>

#include "runtime/atomic_output.h"
#include "runtime/errors.h"
#include "runtime/model_io.h"

namespace strata {
namespace {

uint8_t byte_of(float c) { return static_cast<uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }

std::string file_safe(const std::string& name) {
    std::string s;
    for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
    return s.empty() ? std::string("unnamed") : s;
}

}  // namespace

void write_surface_obj(const SurfaceMesh& s, const std::string& path) {
    AtomicOutput out(path);
    out << "# strata surface: " << static_cast<unsigned long>(s.positions.size()) << " vertices, "
        << static_cast<unsigned long>(s.triangles.size()) << " triangles\n";
    for (std::size_t v = 0; v < s.positions.size(); ++v) {
        const Vec3& p = s.positions[v];
        out << "v " << p.x << ' ' << p.y << ' ' << p.z;
        if (v < s.colors.size()) out << ' ' << s.colors[v][0] << ' ' << s.colors[v][1] << ' ' << s.colors[v][2];
        out << '\n';
    }
    for (const auto& t : s.triangles) out << "f " << (t[0] + 1) << ' ' << (t[1] + 1) << ' ' << (t[2] + 1) << '\n';
    out.commit();
}

void write_surface_ply(const SurfaceMesh& s, const std::string& path) {
    AtomicOutput out(path);
    out << "ply\nformat binary_little_endian 1.0\ncomment written by strata\n";
    out << "element vertex " << static_cast<unsigned long>(s.positions.size()) << "\n";
    out << "property float x\nproperty float y\nproperty float z\n";
    out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "element face " << static_cast<unsigned long>(s.triangles.size()) << "\n";
    out << "property list uchar int vertex_indices\nend_header\n";
    for (std::size_t v = 0; v < s.positions.size(); ++v) {
        float p[3] = {static_cast<float>(s.positions[v].x), static_cast<float>(s.positions[v].y),
                      static_cast<float>(s.positions[v].z)};
        Color3 c = v < s.colors.size() ? s.colors[v] : Color3{0.8f, 0.8f, 0.8f};
        uint8_t rgb[3] = {byte_of(c[0]), byte_of(c[1]), byte_of(c[2])};
        out.write(p, sizeof p);
        out.write(rgb, 3);
    }
    for (const auto& t : s.triangles) {
        uint8_t n = 3;
        out.write(&n, 1);
        out.write(t.data(), 12);
    }
    out.commit();
}

std::vector<std::string> write_surfaces(const TetModel& model, const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir))
        throw RuntimeError(ErrorKind::CannotCreate, "cannot create the folder '" + dir + "': " + ec.message());
    std::vector<std::string> written;
    auto name_of = [&](MaterialId id) { return file_safe(model.materials[id].name); };
    std::vector<bool> present(model.materials.size(), false);
    for (MaterialId mi : model.tet_material) present[mi] = true;
    for (MaterialId mi = 0; mi < model.materials.size(); ++mi) {
        if (!present[mi]) continue;
        std::string p = (std::filesystem::path(dir) / (name_of(mi) + ".ply")).string();
        write_surface_ply(model.material_boundary(mi), p);
        written.push_back(p);
    }
    for (const InterfaceSurface& s : model.interface_surfaces()) {
        if (s.b == kNoMaterial) continue;
        std::string p = (std::filesystem::path(dir) / (name_of(s.a) + "__" + name_of(s.b) + ".ply")).string();
        write_surface_ply(s.mesh, p);
        written.push_back(p);
    }
    return written;
}

}  // namespace strata
