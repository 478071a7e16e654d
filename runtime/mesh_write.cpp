// Plain OBJ / PLY writers for surfaces (extracted interfaces, hulls, test
// output). No OpenMesh: the soup is written exactly as it is.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <ostream>

#include "runtime/atomic_file.h"
#include "runtime/mesh_io.h"

namespace strata {
namespace {

std::uint8_t to_byte(double c) {
    double v = std::clamp(c, 0.0, 1.0) * 255.0 + 0.5;
    return static_cast<std::uint8_t>(v);
}

template <typename T>
void put(std::ostream& out, T value) {
    // PLY binary_little_endian; this code assumes a little-endian host (x86/ARM).
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out.write(bytes, sizeof(T));
}

}  // namespace

void write_obj(const std::string& path, const TriangleMesh& mesh) {
    write_file_atomically(path, [&](std::ostream& out) {
        out << "# written by strata\n" << std::setprecision(9);
        const bool colors = mesh.has_colors();
        for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
            const Vec3& p = mesh.vertices[i];
            out << "v " << p.x << ' ' << p.y << ' ' << p.z;
            if (colors) out << ' ' << mesh.colors[i].x << ' ' << mesh.colors[i].y << ' ' << mesh.colors[i].z;
            out << '\n';
        }
        for (const auto& t : mesh.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
    });
}

void write_ply(const std::string& path, const TriangleMesh& mesh, bool ascii) {
    write_file_atomically(path, [&](std::ostream& out) {
        const bool colors = mesh.has_colors();
        const bool quality = mesh.has_quality();
        out << "ply\nformat " << (ascii ? "ascii" : "binary_little_endian") << " 1.0\ncomment written by strata\n";
        out << "element vertex " << mesh.vertices.size() << "\n";
        out << "property float x\nproperty float y\nproperty float z\n";
        if (colors) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
        if (quality) out << "property float quality\n";
        out << "element face " << mesh.triangles.size() << "\n";
        out << "property list uchar int vertex_indices\nend_header\n";
        if (ascii) out << std::setprecision(9);
        for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
            const Vec3& p = mesh.vertices[i];
            if (ascii) {
                out << static_cast<float>(p.x) << ' ' << static_cast<float>(p.y) << ' ' << static_cast<float>(p.z);
                if (colors)
                    out << ' ' << int(to_byte(mesh.colors[i].x)) << ' ' << int(to_byte(mesh.colors[i].y)) << ' '
                        << int(to_byte(mesh.colors[i].z));
                if (quality) out << ' ' << static_cast<float>(mesh.quality[i]);
                out << '\n';
            } else {
                put(out, static_cast<float>(p.x));
                put(out, static_cast<float>(p.y));
                put(out, static_cast<float>(p.z));
                if (colors) {
                    put(out, to_byte(mesh.colors[i].x));
                    put(out, to_byte(mesh.colors[i].y));
                    put(out, to_byte(mesh.colors[i].z));
                }
                if (quality) put(out, static_cast<float>(mesh.quality[i]));
            }
        }
        for (const auto& t : mesh.triangles) {
            if (ascii) {
                out << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
            } else {
                put(out, std::uint8_t{3});
                for (int v : t) put(out, static_cast<std::int32_t>(v));
            }
        }
    });
}

}  // namespace strata
