// TetGen .node/.ele writer (1-based): one region attribute per tet =
// material index + 1. Both files are synced before either is renamed into
// place, and the .ele is removed again if the .node cannot be.
#include <filesystem>
#include <system_error>

#include "runtime/atomic_output.h"
#include "runtime/model_io.h"

namespace strata {

void write_tetgen(const TetModel& m, const std::string& node_path) {
    std::string ele_path = std::filesystem::path(node_path).replace_extension(".ele").string();
    AtomicOutput node(node_path);
    AtomicOutput ele(ele_path);
    node << "# strata model: " << static_cast<unsigned long>(m.positions.size()) << " vertices\n";
    node << static_cast<unsigned long>(m.positions.size()) << " 3 0 0\n";
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        const Vec3& p = m.positions[v];
        node << static_cast<unsigned long>(v + 1) << ' ' << p.x << ' ' << p.y << ' ' << p.z << '\n';
    }
    // Same orientation as TetGen's own output (positive det(v1-v0, v2-v0, v3-v0)).
    ele << static_cast<unsigned long>(m.tets.size()) << " 4 1\n";
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
        const Tet& k = m.tets[t];
        ele << static_cast<unsigned long>(t + 1) << ' ' << (k[0] + 1) << ' ' << (k[1] + 1) << ' ' << (k[2] + 1) << ' '
            << (k[3] + 1) << ' ' << (m.tet_material[t] + 1) << '\n';
    }
    node.sync();
    ele.sync();
    ele.publish();
    try {
        node.publish();
    } catch (...) {
        std::error_code ec;
        std::filesystem::remove(ele_path, ec);
        throw;
    }
}

}  // namespace strata
