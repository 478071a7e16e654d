// Gmsh 4.1 ASCII writer: one volume entity and one named physical volume
// per material (tag = material index + 1). Element tags are the model's tet
// indices + 1 (elements are listed grouped by material, as the format needs).
#include <algorithm>

#include "runtime/atomic_output.h"
#include "runtime/model_io.h"

namespace strata {

void write_gmsh(const TetModel& m, const std::string& path) {
    const int nm = m.materials.size();
    const std::size_t nt = m.tets.size(), nv = m.positions.size();
    std::vector<std::vector<int32_t>> by_mat(nm);
    std::vector<Box> box(nm);
    for (std::size_t t = 0; t < nt; ++t) {
        int mi = m.tet_material[t];
        if (mi < 0 || mi >= nm) continue;
        by_mat[mi].push_back(static_cast<int32_t>(t));
        for (int32_t v : m.tets[t]) box[mi].extend(m.positions[v]);
    }
    std::vector<int> used;
    for (int i = 0; i < nm; ++i)
        if (!by_mat[i].empty()) used.push_back(i);
    auto quoted = [](std::string s) {
        std::replace(s.begin(), s.end(), '"', '\'');
        return "\"" + s + "\"";
    };
    AtomicOutput out(path);
    out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
    out << "$PhysicalNames\n" << static_cast<int>(used.size()) << "\n";
    for (int i : used) out << "3 " << (i + 1) << ' ' << quoted(m.materials[i].name) << "\n";
    out << "$EndPhysicalNames\n";
    out << "$Entities\n0 0 0 " << static_cast<int>(used.size()) << "\n";
    for (int i : used) {
        const Box& b = box[i];
        out << (i + 1) << ' ' << b.lo.x << ' ' << b.lo.y << ' ' << b.lo.z << ' ' << b.hi.x << ' ' << b.hi.y << ' '
            << b.hi.z << " 1 " << (i + 1) << " 0\n";
    }
    out << "$EndEntities\n";
    out << "$Nodes\n";
    if (used.empty() || nv == 0) {
        out << "0 0 0 0\n";
    } else {
        out << "1 " << static_cast<unsigned long>(nv) << " 1 " << static_cast<unsigned long>(nv) << "\n";
        out << "3 " << (used[0] + 1) << " 0 " << static_cast<unsigned long>(nv) << "\n";
        for (std::size_t v = 0; v < nv; ++v) out << static_cast<unsigned long>(v + 1) << '\n';
        for (const Vec3& p : m.positions) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
    }
    out << "$EndNodes\n";
    out << "$Elements\n";
    std::size_t counted = 0;
    for (int i : used) counted += by_mat[i].size();
    out << static_cast<int>(used.size()) << ' ' << static_cast<unsigned long>(counted) << ' ' << (counted ? 1 : 0) << ' '
        << static_cast<unsigned long>(counted ? nt : 0) << "\n";
    for (int i : used) {
        out << "3 " << (i + 1) << " 4 " << static_cast<unsigned long>(by_mat[i].size()) << "\n";
        for (int32_t t : by_mat[i]) {
            const Tet& k = m.tets[t];
            out << (t + 1) << ' ' << (k[0] + 1) << ' ' << (k[1] + 1) << ' ' << (k[2] + 1) << ' ' << (k[3] + 1) << '\n';
        }
    }
    out << "$EndElements\n";
    out.commit();
}

}  // namespace strata
