// Medit / INRIA .mesh writer (ASCII, version 2): reference of a tet =
// material index + 1, vertices carry reference 0.
#include "runtime/atomic_output.h"
#include "runtime/model_io.h"

namespace strata {

void write_medit(const TetModel& m, const std::string& path) {
    AtomicOutput out(path);
    out << "MeshVersionFormatted 2\nDimension 3\n";
    out << "Vertices\n" << static_cast<unsigned long>(m.positions.size()) << "\n";
    for (const Vec3& p : m.positions) out << p.x << ' ' << p.y << ' ' << p.z << " 0\n";
    out << "Tetrahedra\n" << static_cast<unsigned long>(m.tets.size()) << "\n";
    for (std::size_t t = 0; t < m.tets.size(); ++t) {
        const Tet& k = m.tets[t];
        out << (k[0] + 1) << ' ' << (k[1] + 1) << ' ' << (k[2] + 1) << ' ' << (k[3] + 1) << ' ' << (m.tet_material[t] + 1)
            << '\n';
    }
    out << "End\n";
    out.commit();
}

}  // namespace strata
