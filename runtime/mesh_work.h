// Internal to mesh_improve: an editable tet mesh with vertex -> tet
// incidence, per-tet quality, the original interfaces as a reference, and
// the local queries the improvement actions need. Not a public interface.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "runtime/mesh_improve.h"
#include "runtime/tet_model.h"

namespace strata::improve {

// An unordered pair of materials (air = kNoMaterial) naming one interface.
using Label = int64_t;
inline Label make_label(MaterialId a, MaterialId b) {
    if (a > b) std::swap(a, b);
    return (static_cast<int64_t>(a + 1) << 32) | static_cast<uint32_t>(b + 1);
}

// A face containing a given vertex, seen from its star.
struct StarFace {
    std::array<int32_t, 3> key;  // sorted vertex ids
    std::array<int32_t, 3> v;    // oriented outward from tet t0
    int32_t t0 = -1, t1 = -1;    // the tets on either side (t1 = -1: outer boundary)
    bool interface(const std::vector<MaterialId>& mat) const { return t1 < 0 || mat[t0] != mat[t1]; }
};

// An interface triangle at a vertex, oriented outward from its lower
// material (the only one on the outer boundary).
struct IFace {
    std::array<int32_t, 3> v;
    Label label;
};

// The original interfaces: triangles bucketed in a uniform grid of cell h,
// each inserted into every cell its box grown by `reach` touches, so one
// cell lookup finds everything within `reach` of a point.
class InterfaceReference {
public:
    void build(const std::vector<Vec3>& pos, const std::vector<IFace>& faces, double h, double reach);
    // Distance from p to the nearest original triangle of `label`, or
    // +infinity if none lies within `reach`.
    double distance(const Vec3& p, Label label) const;
    // Closest point on the original triangles of `label`; false if none within reach.
    bool project(const Vec3& p, Label label, Vec3& out) const;

private:
    uint64_t cell_key(int64_t i, int64_t j, int64_t k) const;
    std::array<Vec3, 3> tri(std::size_t i) const { return tris_[i]; }
    std::vector<std::array<Vec3, 3>> tris_;
    std::vector<Label> labels_;
    std::vector<std::pair<uint64_t, int32_t>> cells_;  // sorted (cell, triangle)
    Vec3 origin_;
    double h_ = 1, reach_ = 0;
};

class MeshWork {
public:
    MeshWork(const TetModel& model, const ImproveOptions& options);

    // --- mesh ---------------------------------------------------------------
    std::vector<Vec3> pos;
    std::vector<Tet> tets;
    std::vector<MaterialId> mat;
    std::vector<char> alive;
    std::vector<double> quality;               // Quality(t), kept current
    std::vector<std::vector<int32_t>> vt;      // vertex -> alive tets
    std::vector<TetParams> params;             // empty or one per tet
    bool has_params = false;
    int32_t live_tets = 0;

    // --- settings -----------------------------------------------------------
    ImproveOptions opt;
    double h = 1;            // lattice spacing
    double ideal_volume = 1; // for the V term
    double tol = 0.05;       // current interface tolerance (units of h)
    double volume_tol = 0.002;  // current material volume tolerance (fraction)
    double cos_normal = 0.866;
    double vol_eps = 0;      // tets at or below this volume are refused
    InterfaceReference reference;
    std::vector<double> material_volume0;  // original volume per material
    std::vector<double> material_drift;    // current - original

    // --- change tracking (lets a pass skip tets whose surroundings did not change)
    uint32_t clock = 1;
    std::vector<uint32_t> vstamp;  // per vertex: when its star last changed
    std::vector<uint32_t> tried;   // per tet: when every action last failed on it
    void touch_star(int32_t v);    // stamps every vertex of every tet around v
    void touch_tet(const Tet& t);
    bool clean(int32_t t) const;

    // --- editing ------------------------------------------------------------
    int32_t add_tet(const Tet& t, MaterialId m, const TetParams* p);
    void kill_tet(int32_t t);
    double score(const Tet& t) const;  // Quality of a tet (0 if not positive)
    double quality_at(int32_t t) const { return score(tets[t]); }  // at the current positions
    double volume(const Tet& t) const {
        return signed_volume(pos[t[0]], pos[t[1]], pos[t[2]], pos[t[3]]);
    }

    // --- local queries --------------------------------------------------------
    void star_faces(int32_t v, std::vector<StarFace>& out) const;
    // Interface triangles around v (each once), with their labels.
    void interface_faces(int32_t v, std::vector<IFace>& out) const;
    void interface_faces_from(const std::vector<StarFace>& star, std::vector<IFace>& out) const;
    // One material all round and no outer boundary through v (cached per star change).
    bool is_interior(int32_t v) const;
    mutable std::vector<uint32_t> interior_stamp;
    mutable std::vector<char> interior_cache;
    mutable std::vector<uint32_t> iface_stamp;  // interface faces of non-interior vertices, cached likewise
    mutable std::vector<std::vector<IFace>> iface_cache;
    // Sorted distinct labels of the interfaces through v.
    void labels_of(int32_t v, std::vector<Label>& out) const;
    bool has_edge(int32_t a, int32_t b) const;
    bool has_face(int32_t a, int32_t b, int32_t c) const;
    // Volume budget: would adding delta[m] to each material stay within tolerance?
    bool volume_ok(const std::vector<std::pair<MaterialId, double>>& delta) const;
    void apply_volume(const std::vector<std::pair<MaterialId, double>>& delta);
    // Interface checks for triangles changed by an action: each new triangle
    // keeps its normal within the limit of the old one's and lies within
    // tol * h of the original interface (centroid and edge midpoints).
    bool new_face_ok(const std::array<Vec3, 3>& old_tri, const std::array<Vec3, 3>& new_tri, Label label,
                     bool check_normal = true) const;
    bool near_reference(const Vec3& p, Label label) const;

    // Writes the result back (alive tets in order, unused vertices dropped).
    void write(TetModel& model, const TetModel& original) const;

    // --- actions (each returns true if it changed the mesh) -------------------
    bool try_face_flip(int32_t t, int f, ImproveStats& st);    // 2->3
    bool try_edge_flip(int32_t t, int e, ImproveStats& st);    // 3->2, 2->2, 4->4
    bool try_collapse(int32_t v, int32_t w, ImproveStats& st); // v onto w
    // Minimum quality of v's tets after collapsing onto w (-inf: one would
    // not be positive, or falls below `need`); the cheap part of
    // try_collapse, to rank candidates.
    double collapse_value(int32_t v, int32_t w, double need = -INFINITY) const;
    // Simplifying, a collapse may lower the minimum quality around as long
    // as it stays at or above this (+inf: never lower it).
    double collapse_floor = INFINITY;
    bool try_smooth(int32_t v, ImproveStats& st);
};

// The six edges of a tet as local vertex pairs.
inline constexpr int kTetEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

inline std::array<int32_t, 3> sorted3(int32_t a, int32_t b, int32_t c) {
    if (a > b) std::swap(a, b);
    if (b > c) std::swap(b, c);
    if (a > b) std::swap(a, b);
    return {a, b, c};
}

inline bool tet_has(const Tet& t, int32_t v) { return t[0] == v || t[1] == v || t[2] == v || t[3] == v; }

}  // namespace strata::improve
