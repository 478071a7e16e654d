// Internal to mesh_improve: an editable tet mesh with vertex -> tet
// incidence, per-tet scores, the original interfaces as a reference, and
// the local queries the improvement actions need. Not a public interface.
//
// Setup is linear with a small constant: per-vertex data (stars, interface
// faces) is made on first use, the interface reference reads a triangle
// only when a grid cell first needs it, and in repair mode the model's
// arrays are moved in rather than copied (and moved back by
// write_in_place / give_back).
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <unordered_map>
#include <vector>

#include "runtime/dihedral_score.h"
#include "runtime/interface_reference.h"
#include "runtime/mesh_improve.h"
#include "runtime/tet_model.h"

namespace strata::improve {

// A face containing a given vertex, seen from its star.
struct StarFace {
    std::array<int32_t, 3> key;  // sorted vertex ids
    std::array<int32_t, 3> v;    // oriented outward from tet t0
    int32_t t0 = -1, t1 = -1;    // the tets on either side (t1 = -1: outer boundary)
    bool interface(const std::vector<MaterialId>& mat) const { return t1 < 0 || mat[t0] != mat[t1]; }
};

class MeshWork {
public:
    // Copies the model's arrays; with `take`, moves them out of `model`
    // instead (repair mode: the model must then get them back through
    // write_in_place or give_back, and must not be used meanwhile).
    MeshWork(TetModel& model, const ImproveOptions& options, bool take = false);

    // --- mesh ---------------------------------------------------------------
    std::vector<Vec3> pos;
    std::vector<Tet> tets;
    std::vector<MaterialId> mat;
    std::vector<char> alive;
    std::vector<double> quality;               // score(t), kept current
    std::vector<TetParams> params;             // empty or one per tet
    bool has_params = false;
    int32_t live_tets = 0;
    std::size_t num_input_tets = 0;            // tets [0, n) are the input's, in order

    // vertex -> alive tets (input ones ascending, then new ones as made)
    const std::vector<int32_t>& star(int32_t v) const { return cache(v).star; }

    // --- settings -----------------------------------------------------------
    ImproveOptions opt;
    // Repair mode (opt.repair_below_dihedral_deg > 0): score() is the
    // dihedral score (runtime/dihedral_score.h) instead of the paper's
    // Quality; collapses must raise the minimum by collapse_gain, smoothing
    // by smooth_gain.
    bool repair = false;
    DihedralScore dihedral;
    double collapse_gain = -INFINITY;  // improving: a collapse may keep the minimum (>= before)
    double smooth_gain = 0.01;         // of the score's units (Quality: 0..10)
    double h = 1;            // lattice spacing
    double ideal_volume = 1; // for the V term
    double tol = 0.05;       // current interface tolerance (units of h)
    double volume_tol = 0.002;  // current material volume tolerance (fraction)
    double cos_normal = 0.866;
    double vol_eps = 0;      // tets at or below this volume are refused
    InterfaceReference reference;
    std::vector<double> material_volume0;  // original volume per material
    std::vector<double> material_drift;    // current - original
    // Repair mode: extreme dihedral angles of the input (degrees).
    double input_min_dihedral = 0, input_max_dihedral = 0;

    // --- change tracking (lets a pass skip tets whose surroundings did not change)
    uint32_t clock = 1;
    std::vector<uint32_t> vstamp;  // per vertex: when its star last changed
    std::vector<uint32_t> tried;   // per tet: when every action last failed on it
    void touch_star(int32_t v);    // stamps every vertex of every tet around v
    void touch_tet(const Tet& t);
    bool clean(int32_t t) const;
    // When log_touched is set, every stamped vertex is also appended to
    // `touched`, and every tet made (add_tet) or reshaped (smoothing) to
    // `changed` (the repair loop re-queues the bad tets among them).
    bool log_touched = false;
    std::vector<int32_t> touched;
    std::vector<int32_t> changed;

    // --- editing ------------------------------------------------------------
    int32_t add_tet(const Tet& t, MaterialId m, const TetParams* p);
    void kill_tet(int32_t t);
    double score(const Tet& t) const;  // Quality / dihedral score of a tet (0 if not positive)
    double quality_at(int32_t t) const { return score(tets[t]); }  // at the current positions
    double volume(const Tet& t) const {
        return signed_volume(pos[t[0]], pos[t[1]], pos[t[2]], pos[t[3]]);
    }
    // Call before moving a vertex (even tentatively): the reference keeps
    // reading its original position.
    void remember_position(int32_t v) {
        if (!moved_.count(v)) moved_.emplace(v, pos[v]);
    }
    const Vec3& original_position(int32_t v) const {
        auto it = moved_.find(v);
        return it == moved_.end() ? pos[v] : it->second;
    }

    // --- local queries --------------------------------------------------------
    void star_faces(int32_t v, std::vector<StarFace>& out) const;
    // Interface triangles around v (each once), with their labels.
    void interface_faces(int32_t v, std::vector<IFace>& out) const;
    void interface_faces_from(const std::vector<StarFace>& star, std::vector<IFace>& out) const;
    // One material all round and no outer boundary through v (cached per star change).
    bool is_interior(int32_t v) const;
    // The vertices sharing a tet with v, ascending; kept until v's star's
    // topology changes (the smoothing's Laplacian and the collapse
    // candidates asked it afresh, a sort each, 7 % of a simplification).
    const std::vector<int32_t>& star_neighbours(int32_t v) const;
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
    // Writes the result into the model it was taken from (take = true), in
    // place: surviving input tets keep their order, new tets fill the
    // freed slots (in order of creation) and then go at the end, remaining
    // holes are closed; unused vertices are dropped. Neighbours are
    // recomputed only around the changed tets, the boundary triangles
    // rebuilt. Consumes this MeshWork's arrays.
    void write_in_place(TetModel& model);
    // Gives the arrays back unchanged (take = true and nothing was done).
    void give_back(TetModel& model);

    // --- actions (each returns true if it changed the mesh) -------------------
    bool try_face_flip(int32_t t, int f, ImproveStats& st);    // 2->3
    bool try_edge_flip(int32_t t, int e, ImproveStats& st);    // 3->2, 2->2, 4->4
    bool try_collapse(int32_t v, int32_t w, ImproveStats& st); // v onto w
    // Minimum quality of v's tets after collapsing onto w (-inf: one would
    // not be positive, or falls below `need`); the cheap part of
    // try_collapse, to rank candidates.
    double collapse_value(int32_t v, int32_t w, double need = -INFINITY) const;
    // v's neighbours w with collapse_value(v, w, need) >= need, need the
    // minimum quality of v's tets or collapse_floor if lower, with those
    // values, in ascending order of w. Kept until something in v's star
    // changes (vstamp) or the floor does: the loop asks it of every vertex
    // of every tet it tries, about 20 times a vertex between changes.
    struct CollapseCandidate {
        int32_t w;
        double value;
    };
    const std::vector<CollapseCandidate>& collapse_candidates(int32_t v) const;
    // Simplifying, a collapse may lower the minimum quality around as long
    // as it stays at or above this (+inf: never lower it).
    double collapse_floor = INFINITY;
    bool try_smooth(int32_t v, ImproveStats& st);
    // Repair: splits edge e of t at a new vertex placed by a compass search
    // in the ring of tets round the edge (runtime/edge_split.cpp), if the
    // ring is closed and of t's material and the split brings every tet of
    // it within the bounds.
    bool try_edge_split(int32_t t, int e, ImproveStats& st);
    // Appends a vertex inside material m (for its default colour on write).
    int32_t add_vertex(const Vec3& p, MaterialId m);
    std::vector<MaterialId> new_vertex_material;  // of the vertices add_vertex made, in order
    // Relabelling (runtime/tet_relabel.cpp): may tet t, every vertex on an
    // interface, take material m from a face neighbour (the interface moved
    // within max_interface_tolerance * h, volumes within budget)?
    // set_material makes the change (p: the tet's parameters after it, when
    // the model has them).
    bool relabel_ok(int32_t t, MaterialId m) const;
    // Relabelling t from `old` to m keeps both materials' boundaries
    // manifold (across[f]: the material across face f): see tet_relabel.cpp.
    bool relabel_keeps_manifolds(int32_t t, MaterialId old, MaterialId m, const MaterialId* across) const;
    void set_material(int32_t t, MaterialId m, const TetParams* p);
    int32_t face_neighbour(int32_t t, int f) const;  // the tet across face f, or -1
    // Volume-preserving placement (see ImproveOptions): smoothing removes
    // the displacement's component along the volume gradient; a collapse
    // v -> w on one interface moves w to give the volume it cut off back,
    // if that passes every check (else w stays).
    bool preserve_volume() const { return repair ? opt.repair_preserve_volume : opt.improve_preserve_volume; }
    bool place_for_volume(int32_t v, int32_t w, Label label, const std::vector<Tet>& moved,
                          const std::vector<MaterialId>& moved_mat, double before,
                          std::vector<std::pair<MaterialId, double>>& delta, Vec3& w_to);

private:
    // What is known about a vertex, made on first use.
    struct VertexCache {
        std::vector<int32_t> star;
        std::vector<IFace> iface;  // interface faces of a non-interior vertex
        // The star's topology version: bumped when a tet joins or leaves the
        // star or changes material (add_tet, kill_tet, relabel), not when a
        // vertex moves. Whether v is interior and its interface faces depend
        // on nothing else, so they are kept across moves (vstamp moves on
        // with every move around v; recomputing them was a tenth of a
        // simplification's time: interface_faces 12.8 % -> 2.4 % of it,
        // perf, the spheres at 20 cells to half).
        uint32_t topo = 0;
        uint32_t iface_stamp = 0, interior_stamp = 0;  // topo + 1 when computed
        char interior = 0;
        std::vector<int32_t> neighbours;          // star_neighbours(v)
        uint32_t neighbours_stamp = 0;            // topo + 1 when computed
        std::vector<CollapseCandidate> collapse;  // collapse_candidates(v)
        uint32_t collapse_stamp = 0;              // vstamp + 1 when computed
        double collapse_floor_at = 0;
    };
    VertexCache& cache(int32_t v) const {
        int32_t i = slot_[v];
        if (i < 0) i = make_cache(v);
        return pool_[i];
    }
    int32_t make_cache(int32_t v) const;
    void interface_source(int64_t id, InterfaceReference::Triangle& out) const;

    mutable std::vector<int32_t> slot_;      // vertex -> index in pool_, or -1
    mutable std::deque<VertexCache> pool_;   // (a deque: references stay valid as it grows)
    const TetModel::Topology* topo_ = nullptr;  // the input's vertex -> tets
    const std::vector<std::array<int32_t, 4>>* nb0_ = nullptr;  // the input's face neighbours
    std::vector<std::array<int32_t, 4>> own_nb_;  // ... when the model had none
    std::unordered_map<int32_t, Vec3> moved_;     // original positions of vertices moved
    // Edge removal's memory (try_edge_flip): vertex_changed_[x] is clock + 1
    // when x last moved or a tet of its star was made, removed or relabelled;
    // edge_failed_[t][e] the clock when removing tet t's edge e last failed
    // for reasons of its ring alone (its shape, the edges its vertices
    // have: not the tolerances or the volume budget), 0 if never. Such a
    // failure repeats while no vertex of the ring changes, so it is not
    // tried again: 839 k of them on the spheres at 20 cells simplified to
    // half (none of which succeeded when run anyway), the improvement 15 %
    // and the simplification 7 % faster, the same models.
    std::vector<uint32_t> vertex_changed_;
    std::vector<std::array<uint32_t, 6>> edge_failed_;
    void mark_vertex_changed(int32_t v) { vertex_changed_[v] = clock + 1; }
    // A tet of v's star was made, removed or relabelled.
    void star_changed(VertexCache& c, int32_t v) {
        ++c.topo;
        mark_vertex_changed(v);
    }
    // A smoothing of v that failed for local reasons only (no position
    // refused by the volume budget, which depends on the whole mesh) fails
    // again until something in v's star changes (vstamp[v] moves on) or the
    // interface tolerance does: the clock and tolerance of that failure
    // (0: none). The loops try each vertex once per tet around it.
    std::vector<uint32_t> smooth_failed_;
    std::vector<double> smooth_failed_tol_;
};

// The 26 unit directions to the neighbours of a cube's centre.
inline const std::vector<Vec3>& compass_directions() {
    static const std::vector<Vec3> dirs = [] {
        std::vector<Vec3> d;
        for (int x = -1; x <= 1; ++x)
            for (int y = -1; y <= 1; ++y)
                for (int z = -1; z <= 1; ++z)
                    if (x || y || z) d.push_back(normalize(Vec3{double(x), double(y), double(z)}));
        return d;
    }();
    return dirs;
}

// Compass search on a minimum over a star (repair's smoothing and edge
// split): from `at` (value q), each round tries the 26 directions at
// step * unit and moves to the best point whose value beats q by `gain`,
// up to 8 moves a step; the step halves from `first` while above `last`
// and done(q) is false. trial(c, need, p) gives the value at c (or at the
// point p it places c at), or -1 if refused or not above need.
template <class Trial, class Done>
void compass_search(Vec3& at, double& q, double first, double last, double unit, double gain, Trial&& trial,
                    Done&& done) {
    for (double step = first; step > last && !done(q); step *= 0.5)
        for (int moves = 0; moves < 8; ++moves) {
            Vec3 next = at;
            double next_q = q;
            for (const Vec3& d : compass_directions()) {
                Vec3 p;
                const double v = trial(at + d * (step * unit), next_q + gain, p);
                if (v > 0) next = p, next_q = v;
            }
            if (next_q == q) break;
            at = next, q = next_q;
        }
}

inline std::array<int32_t, 3> sorted3(int32_t a, int32_t b, int32_t c) {
    if (a > b) std::swap(a, b);
    if (b > c) std::swap(b, c);
    if (a > b) std::swap(a, b);
    return {a, b, c};
}

inline bool tet_has(const Tet& t, int32_t v) { return t[0] == v || t[1] == v || t[2] == v || t[3] == v; }

}  // namespace strata::improve
