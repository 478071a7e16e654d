// Lattice mesher, paper §4.3 (see lattice_mesher.h). Instead of the paper's
// recursive per-edge splits, the cut at each level is a conforming plane
// cut of the linear interpolant (tet_cutting.h), applied to all tets one
// level at a time: volumes in precedence order, each volume's levels in
// increasing order. Vertices carry the samples of every volume (interpolated
// along edges for new vertices, which is exact for the piecewise-linear
// interpolant inside each lattice tet), so later levels see the same linear
// functions. Levels where the material does not change are not cut; a
// vertex strictly inside a region claimed by a higher-priority volume is
// classed "on the level" for lower volumes, so their cuts stop at the
// claimed region (the classification is per vertex, hence still conforming).
//
// Storage is a list of chunks (slabs of lattice cells) processed in
// parallel; crossing vertices are numbered by their sorted edge keys, so the
// output is the same for any thread count.
#include "runtime/lattice_mesher.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <memory>
#include <optional>

#include "runtime/adaptive_bcc_band.h"
#include "runtime/bcc_lattice.h"
#include "runtime/errors.h"
#include "runtime/progress.h"
#include "runtime/graded_lattice.h"
#include "runtime/huge_arena.h"
#include "runtime/huge_pages.h"
#include "runtime/interface_fit.h"
#include "runtime/lattice_warp.h"
#include "runtime/octree_bcc_lattice.h"
#include "runtime/procedural_features.h"
#include "runtime/tet_cutting.h"

namespace strata {
namespace {

using detail::TetChunk;

// Five-tet decompositions of the unit cube for even and odd cells, corners
// numbered dx + 2 dy + 4 dz, each tet positively oriented.
struct CubeSplit {
    int tet[2][5][4];
    CubeSplit() {
        const int central[2][4] = {{0, 3, 5, 6}, {1, 2, 4, 7}};
        for (int p = 0; p < 2; ++p) {
            int n = 0;
            auto add = [&](int a, int b, int c, int d) {
                auto off = [](int c) { return std::array<int, 3>{c & 1, (c >> 1) & 1, (c >> 2) & 1}; };
                auto A = off(a), B = off(b), C = off(c), D = off(d);
                int u[3], v[3], w[3];
                for (int i = 0; i < 3; ++i) u[i] = B[i] - A[i], v[i] = C[i] - A[i], w[i] = D[i] - A[i];
                int det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                          u[2] * (v[0] * w[1] - v[1] * w[0]);
                if (det < 0) std::swap(c, d);
                tet[p][n][0] = a, tet[p][n][1] = b, tet[p][n][2] = c, tet[p][n][3] = d;
                ++n;
            };
            const int* s = central[p];
            add(s[0], s[1], s[2], s[3]);
            for (int c = 0; c < 8; ++c) {
                if (std::find(s, s + 4, c) != s + 4) continue;
                int nb[3], k = 0;
                for (int bit = 0; bit < 3; ++bit) nb[k++] = c ^ (1 << bit);  // the three cube neighbours
                add(c, nb[0], nb[1], nb[2]);
            }
        }
    }
};
const CubeSplit kCube;

constexpr double kMinT = 1e-4;              // crossings stay this far (edge fraction) from vertices
constexpr int32_t kNonF = INT32_MIN;       // vertex not touching the procedural region
constexpr int32_t kCrossF = INT32_MIN + 1;  // vertex on a procedural material boundary

struct VolumeInfo {
    const SampledVolume* sv = nullptr;
    const float* samples = nullptr;                 // sv->values, or `clamped`
    std::vector<float> clamped;                     // copy with non-finite / huge values limited
    int range_offset = 0;                           // global range ids
    std::vector<double> levels;                     // levels where the result changes, sorted
    std::vector<double> bounds;                     // every finite range bound (levels, claim ends)
    std::vector<double> level_accuracy;             // per level: adaptive tolerance (0 = always fine)
    bool procedural = false;                        // some range is procedural
    std::vector<std::pair<double, double>> claims;  // value intervals giving a material, merged
    double envelope_top = -INFINITY;                // top of the outermost claim: below it, inside the volume
    double eps = 0;                                 // snapping distance of this volume's values
};

bool gives_material(const Substance& s) { return s.is_procedural() || s.material != kNoMaterial; }

class Mesher {
public:
    Mesher(const SampledScene& sc, const MaterialTable& mt, const LatticeOptions& opt)
        : sc_(sc), mt_(mt), opt_(opt), g_(sc.grid) {}

    TetModel run(LatticeStats* stats);

private:
    // --- vertex data ------------------------------------------------------
    double value(int32_t v, int w) const {
        return v < G_ ? static_cast<double>(vols_[w].samples[static_cast<std::size_t>(v)])
                      : nval_[static_cast<std::size_t>(v - G_) * nvol_ + w];
    }
    Vec3 position(int32_t v) const {
        if (v >= G_) return npos_[static_cast<std::size_t>(v - G_)];
        // 32-bit division: ids are below 2^31
        uint32_t idx = static_cast<uint32_t>(v);
        const uint32_t nx = static_cast<uint32_t>(g_.nx), ny = static_cast<uint32_t>(g_.ny);
        int i = static_cast<int>(idx % nx);
        idx /= nx;
        int j = static_cast<int>(idx % ny);
        int k = static_cast<int>(idx / ny);
        return g_.point(i, j, k);
    }
    int32_t num_vertices() const { return G_ + static_cast<int32_t>(npos_.size()); }

    // --- ranges -----------------------------------------------------------
    int range_of(int w, double x) const {
        const auto& rs = vols_[w].sv->ranges;
        for (std::size_t r = 0; r < rs.size(); ++r)
            if (x >= rs[r].lo && x <= rs[r].hi) return static_cast<int>(r);
        return -1;
    }
    // -1: no material; >= 0 material id; procedural ranges get unique keys.
    long substance_key(int w, int r) const {
        if (r < 0) return -1;
        const Substance& s = vols_[w].sv->ranges[r].substance;
        if (!gives_material(s)) return -1;
        if (s.is_procedural()) return (1L << 40) + vols_[w].range_offset + r;
        return s.material;
    }
    // The range of volume w holding tet t: read at its vertex farthest from
    // every level (the tet lies between two consecutive levels), or at the
    // centroid if every vertex is on a level.
    int tet_range(int w, const Tet& t) const { return range_of(w, tet_value(w, t)); }
    double tet_value(int w, const Tet& t) const {
        const auto& L = vols_[w].levels;
        double best = -1, x = value(t[0], w);
        for (int i = 0; i < 4; ++i) {
            double xi = value(t[i], w), margin = INFINITY;
            for (double l : L) margin = std::min(margin, std::abs(xi - l));
            if (margin > best) best = margin, x = xi;
        }
        // All four on levels (a tet spanning a thin layer): the centroid is
        // strictly between them.
        if (best <= vols_[w].eps) x = 0.25 * (value(t[0], w) + value(t[1], w) + value(t[2], w) + value(t[3], w));
        return x;
    }
    // Value x of volume u lies in a cavity of u: below u's outermost
    // material level, in no range giving a material (the hollow inside a
    // shell). A volume wrapping u gives no material there (scene.h:
    // LayeredVolume::wrapped), though its gap range reaches below 0.
    bool in_cavity(int u, double x) const {
        return x < vols_[u].envelope_top && substance_key(u, range_of(u, x)) < 0;
    }
    // Tet t (between consecutive levels of every earlier volume) lies in a
    // region a volume before w claims: cut_level classes the vertices
    // strictly inside such regions as on w's levels.
    bool claimed_above(int w, const Tet& t) const {
        for (int u = 0; u < w; ++u) {
            const double y = tet_value(u, t);
            if (u >= first_wrapped(w) && y < vols_[u].envelope_top) return true;
            for (const auto& iv : vols_[u].claims)
                if (y > iv.first && y < iv.second) return true;
        }
        return false;
    }
    // The volumes w wraps: [first_wrapped(w), w).
    int first_wrapped(int w) const { return std::max(0, w - vols_[w].sv->wrapped); }

    void setup_volumes();
    void generate_lattice_tets();
    void generate_bcc_tets();
    bool cell_is_air(const int32_t* corner) const;
    void generate_adaptive_tets();
    void generate_octree_tets();
    void add_centres(const std::vector<std::array<int, 3>>& cells);
    void chunk_lattice_tets(std::vector<Tet>& tets);
    struct Crossing {
        int w;
        double level, tol;
    };
    struct Crossings {
        std::array<Crossing, 32> at;
        int n = 0;
    };
    CellVerdict adaptive_verdict(const LatticeTet& t) const;
    CellVerdict octree_verdict(const OctreeCell& c) const;
    template <class ForInside>
    std::optional<CellVerdict> box_verdict(const int* lo, const int* hi, bool finest, ForInside&& for_inside,
                                           Crossings& cr) const;
    bool within_tolerance(const Crossing& c, double interp, double f, double band) const;
    MaterialId sample_material(std::size_t at) const;
    bool close_to_fine_level(const int* lo, const int* hi) const;
    double centre_value(int i, int j, int k, int w) const;
    void cut_level(int w, double level);
    void warp_level(int w, double level);
    void count_warps(const detail::WarpStats& ws);
    template <class Locate>
    void warp_procedural(int32_t tag, int32_t m, Locate&& locate, std::vector<int32_t>& fmat,
                         std::vector<std::pair<int32_t, int32_t>>& pairs);
    bool keeps_levels(int32_t a, int32_t b, double t, int w, double level) const;
    bool edge_in_levels(int32_t v, const std::vector<std::array<int32_t, 2>>& others, int w, double level) const;
    void assign_tags();
    void procedural_group(int tag);
    TetModel assemble();
    // The fit of the interface vertices to their levels (interface_fit.h):
    // level_of_[v] for the model's vertices, set by assemble(); fit_levels_
    // lists the (volume, level) pairs it indexes.
    void fit_interfaces(TetModel& model);
    double level_residual(int32_t level, const Vec3& p, Vec3& gradient, double hessian[6]) const;
    std::vector<int32_t> level_of_;
    std::vector<std::pair<int, double>> fit_levels_;

    // Adds the crossing vertices of `keys`, positions/values by `make`.
    // Position and every volume's value at a + t (b - a): exact for the
    // piecewise-linear interpolant along the edge.
    void interpolate(int32_t a, int32_t b, double t, Vec3& p, double* vals) const;
    // Appends that vertex (warping); returns its id.
    int32_t append_on_edge(int32_t a, int32_t b, double t);
    template <class Make>
    void add_vertices(const std::vector<uint64_t>& keys, Make&& make);

    const SampledScene& sc_;
    const MaterialTable& mt_;
    LatticeOptions opt_;
    Grid g_;
    int32_t G_ = 0;
    int32_t warpable_ = 0;  // ids below are warpable: lattice points (and Bcc cell centres)
    // ids below may slide within their level sets (warp_procedural): those
    // made by the level cuts; procedural boundary vertices stay put
    int32_t slidable_below_ = INT32_MAX;
    int nvol_ = 0;
    bool material_accuracy_ = false;  // some material has an accuracy (adaptive)
    std::vector<VolumeInfo> vols_;
    std::vector<const LayerRange*> range_by_tag_;
    std::vector<Vec3> npos_;
    std::vector<double> nval_;
    std::unique_ptr<HugeArena> arena_;  // the chunks' storage (uniform lattices)
    std::vector<TetChunk> chunks_;
    std::vector<int8_t> cls_;
    std::unique_ptr<Progress> progress_;
    LatticeStats st_;
};

void Mesher::setup_volumes() {
    nvol_ = static_cast<int>(sc_.volumes.size());
    for (const Material& m : mt_.all())
        if (m.accuracy >= 0) material_accuracy_ = true;
    vols_.resize(nvol_);
    int offset = 0;
    for (int w = 0; w < nvol_; ++w) {
        VolumeInfo& vi = vols_[w];
        vi.sv = &sc_.volumes[w];
        if (vi.sv->values.size() != g_.size())
            throw RuntimeError(ErrorKind::BadInput, "volume '" + vi.sv->name + "' has " +
                                                        std::to_string(vi.sv->values.size()) + " samples, the lattice has " +
                                                        std::to_string(g_.size()) + " vertices");
        vi.samples = vi.sv->values.data();
        {
            // Samplers may leave +-inf (or huge values) beyond their band. The
            // linear interpolant needs finite values: limit them to the levels
            // +- the lattice diagonal, which keeps every crossing where it was
            // to within the band and off the vertices.
            double lo = INFINITY, hi = -INFINITY;
            for (const auto& r : vi.sv->ranges) {
                if (std::isfinite(r.lo)) lo = std::min(lo, r.lo), hi = std::max(hi, r.lo);
                if (std::isfinite(r.hi)) lo = std::min(lo, r.hi), hi = std::max(hi, r.hi);
            }
            if (!std::isfinite(lo)) lo = hi = 0;
            double diag = length(g_.bounds().size()) + g_.h;
            float fmin = static_cast<float>(lo - diag), fmax = static_cast<float>(hi + diag);
            bool need = false;
            for (float x : vi.sv->values)
                if (!(x >= fmin && x <= fmax)) need = true;
            if (need) {
                vi.clamped.resize(vi.sv->values.size());
                for (std::size_t i = 0; i < vi.clamped.size(); ++i) {
                    float x = vi.sv->values[i];
                    vi.clamped[i] = std::isnan(x) ? fmax : std::clamp(x, fmin, fmax);
                }
                vi.samples = vi.clamped.data();
            }
        }
        vi.range_offset = offset;
        const auto& rs = vi.sv->ranges;
        for (const auto& r : rs) range_by_tag_.push_back(&r);
        offset += static_cast<int>(rs.size());
        std::vector<double> cand;
        for (const auto& r : rs) {
            if (std::isfinite(r.lo)) cand.push_back(r.lo);
            if (std::isfinite(r.hi)) cand.push_back(r.hi);
        }
        std::sort(cand.begin(), cand.end());
        cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
        vi.bounds = cand;
        for (double L : cand) {
            int below = -1, above = -1;
            for (std::size_t r = 0; r < rs.size(); ++r) {
                if (below < 0 && rs[r].lo < L && L <= rs[r].hi) below = static_cast<int>(r);
                if (above < 0 && rs[r].lo <= L && L < rs[r].hi) above = static_cast<int>(r);
            }
            if (substance_key(w, below) != substance_key(w, above)) {
                vi.levels.push_back(L);
                // the stricter of the two layers it bounds
                double acc = INFINITY;
                for (int r : {below, above}) {
                    if (r < 0) continue;
                    if (rs[r].accuracy >= 0) acc = std::min(acc, rs[r].accuracy);
                    const Substance& sub = rs[r].substance;
                    if (!sub.is_procedural() && sub.material >= 0 && sub.material < mt_.size() &&
                        mt_[sub.material].accuracy >= 0)
                        acc = std::min(acc, mt_[sub.material].accuracy);
                }
                if (!std::isfinite(acc)) acc = std::max(0.0, opt_.adaptive_accuracy);
                vi.level_accuracy.push_back(acc);
            }
        }
        for (const auto& r : rs)
            if (r.substance.is_procedural()) vi.procedural = true;
        // Snap within snap * h, but never more than a quarter of the thinnest
        // layer, so no layer can collapse onto one vertex.
        vi.eps = opt_.snap * g_.h;
        for (std::size_t i = 1; i < vi.levels.size(); ++i) vi.eps = std::min(vi.eps, 0.25 * (vi.levels[i] - vi.levels[i - 1]));
        for (std::size_t r = 0; r < rs.size(); ++r) {
            if (substance_key(w, static_cast<int>(r)) < 0) continue;
            if (!vi.claims.empty() && vi.claims.back().second >= rs[r].lo)
                vi.claims.back().second = std::max(vi.claims.back().second, rs[r].hi);
            else
                vi.claims.emplace_back(rs[r].lo, rs[r].hi);
        }
        if (!vi.claims.empty()) vi.envelope_top = vi.claims.back().second;
    }
}

void Mesher::generate_lattice_tets() {
    const int cx = g_.nx - 1, cy = g_.ny - 1, cz = g_.nz - 1;
    const int rows = std::max(1, 4096 / std::max(cx, 1));
    const int jblocks = (cy + rows - 1) / rows;
    // room for 5 tets a cell and the pieces of later cuts, in one arena
    arena_ = std::make_unique<HugeArena>(static_cast<std::size_t>(cx) * cy * cz * 7 * (sizeof(Tet) + sizeof(int32_t)) +
                                         (std::size_t(4) << 20));
    chunks_.clear();
    chunks_.reserve(static_cast<std::size_t>(cz) * jblocks);
    for (std::size_t c = 0; c < static_cast<std::size_t>(cz) * jblocks; ++c) chunks_.emplace_back(arena_.get());
    tbb::parallel_for(0, static_cast<int>(chunks_.size()), [&](int c) {
        int k = c / jblocks, j0 = (c % jblocks) * rows, j1 = std::min(cy, j0 + rows);
        TetChunk& ch = chunks_[c];
        // room for the pieces of later cuts, so they rarely reallocate
        std::size_t cap = static_cast<std::size_t>(j1 - j0) * cx * 5;
        ch.tets.reserve(cap + cap / 4);
        ch.tag.reserve(cap + cap / 4);
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < cx; ++i) {
                int32_t corner[8];
                for (int q = 0; q < 8; ++q)
                    corner[q] = static_cast<int32_t>(g_.index(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1)));
                if (cell_is_air(corner)) continue;
                int p = (i + j + k) & 1;
                for (const auto& tt : kCube.tet[p]) {
                    ch.tets.push_back(Tet{corner[tt[0]], corner[tt[1]], corner[tt[2]], corner[tt[3]]});
                    ch.tag.push_back(-1);
                }
            }
        if (progress_) progress_->advance();
    });
    for (const auto& ch : chunks_) st_.lattice_tets += ch.tets.size();
}

// The background lattice keeps a cell unless it is air: no volume gives a
// material there and no level is near (warping needs complete stars
// around the vertices it moves: keep the cells next to a level too).
bool Mesher::cell_is_air(const int32_t* corner) const {
    for (int w = 0; w < nvol_; ++w) {
        double mn = INFINITY, mx = -INFINITY;
        for (int q = 0; q < 8; ++q) {
            double x = value(corner[q], w);
            mn = std::min(mn, x), mx = std::max(mx, x);
        }
        const double margin = vols_[w].eps + (opt_.warp > 0 ? 0.5 * (mx - mn) : 0.0);
        for (double L : vols_[w].levels)
            if (L >= mn - margin && L <= mx + margin) return false;
        if (substance_key(w, range_of(w, mn)) >= 0) return false;
    }
    return true;
}

// BCC lattice (bcc_lattice.h): the kept cells' centres are appended as new
// vertices. Their values, for every volume, are tricubic interpolants of the
// 4x4x4 samples around (tensor product of the cubic through four points at
// its midpoint, weights (-1, 9, 9, -1) / 16; O(h^4)), limited to the range
// of the cell's 8 corners; the trilinear one (mean of the corners) in the
// lattice's boundary cells and where the stencil holds a clamped sample. The trilinear interpolant of a convex field like
// a distance is biased (interfaces moved inward): on nested spheres the
// cubic values halve the volume error and the interface distance
// (bench_warp), below the five-tet lattice's.
void Mesher::generate_bcc_tets() {
    const int cx = g_.nx - 1, cy = g_.ny - 1, cz = g_.nz - 1;
    const std::size_t ncells = static_cast<std::size_t>(cx) * cy * cz;
    std::vector<uint8_t> kept;
    reserve_huge(kept, ncells);
    kept.assign(ncells, 0);
    tbb::parallel_for(0, cz, [&](int k) {
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i) {
                int32_t corner[8];
                for (int q = 0; q < 8; ++q)
                    corner[q] = static_cast<int32_t>(g_.index(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1)));
                kept[(static_cast<std::size_t>(k) * cy + j) * cx + i] = !cell_is_air(corner);
            }
    });
    std::size_t nkept = 0;
    for (uint8_t b : kept) nkept += b;
    if (static_cast<std::size_t>(G_) + nkept >= static_cast<std::size_t>(INT32_MAX) / 2)
        throw RuntimeError(ErrorKind::Resource, "the BCC lattice needs more than 2^30 vertices; lower the resolution");
    std::vector<int32_t> centre;
    detail::number_bcc_centres(kept, G_, centre);
    std::vector<uint8_t>().swap(kept);
    // room for the crossing vertices of the cuts too (untouched room is free)
    reserve_room(npos_, 2 * nkept + 4096);
    reserve_room(nval_, (2 * nkept + 4096) * nvol_);
    npos_.resize(nkept);
    nval_.resize(nkept * nvol_);
    tbb::parallel_for(0, cz, [&](int k) {
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i) {
                const int32_t c = centre[(static_cast<std::size_t>(k) * cy + j) * cx + i];
                if (c < 0) continue;
                const std::size_t r = static_cast<std::size_t>(c - G_);
                npos_[r] = g_.point(i, j, k) + Vec3{0.5 * g_.h, 0.5 * g_.h, 0.5 * g_.h};
                for (int w = 0; w < nvol_; ++w) nval_[r * nvol_ + w] = centre_value(i, j, k, w);
            }
    });
    if (opt_.warp_centres) warpable_ = G_ + static_cast<int32_t>(nkept);
    // 12 tets a kept cell and room for the pieces of the cuts (as reserved
    // by bcc_lattice_tets), in one arena
    arena_ = std::make_unique<HugeArena>(nkept * 15 * (sizeof(Tet) + sizeof(int32_t)) + (std::size_t(4) << 20));
    detail::bcc_lattice_tets(g_.nx, g_.ny, g_.nz, centre, std::max(1, 4096 / std::max(cx, 1)), chunks_, arena_.get());
    if (progress_) progress_->advance(chunks_.size());
    for (const auto& ch : chunks_) st_.lattice_tets += ch.tets.size();
}

// The adaptive lattice's predicate: Refine where a level crosses the tet's
// bounding box (samples inside it on both sides) unless the tet's linear
// interpolant puts the level where the samples do, or where a procedural
// substance needs the lattice spacing; Keep where some volume gives a
// material or a level is near (warping needs the stars of near-level
// vertices complete); else the tet is air.
//
// "Puts the level where the samples do": the interface the tet makes is the
// level set of its interpolant I, and at a point q of it the true field is
// f(q) = L + (f - I)(q), so for a distance-like field the interface strays
// by about |f - I| there (paper §4.4: "collapse grid cells that are
// accurately represented by interpolation"). The test reads f - I at the
// lattice points inside the tet that lie within a lattice spacing (plus the
// tolerance) of the level by I or by f -- errors far from the level move no
// interface -- against that level's tolerance: its layers' accuracy, its
// materials' accuracy (and that of every material meeting in the tet, when
// some material sets one), else LatticeOptions::adaptive_accuracy.
CellVerdict Mesher::adaptive_verdict(const LatticeTet& t) const {
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = hi[a] = t.v[0][a];
        for (int i = 1; i < 4; ++i) lo[a] = std::min(lo[a], t.v[i][a]), hi[a] = std::max(hi[a], t.v[i][a]);
    }
    // the lattice points inside the tet (barycentric coordinates >= 0)
    const Vec3 P[4] = {Vec3{double(t.v[0][0]), double(t.v[0][1]), double(t.v[0][2])},
                       Vec3{double(t.v[1][0]), double(t.v[1][1]), double(t.v[1][2])},
                       Vec3{double(t.v[2][0]), double(t.v[2][1]), double(t.v[2][2])},
                       Vec3{double(t.v[3][0]), double(t.v[3][1]), double(t.v[3][2])}};
    const double vol = signed_volume(P[0], P[1], P[2], P[3]);
    std::size_t corner[4];
    for (int i = 0; i < 4; ++i) corner[i] = g_.index(t.v[i][0], t.v[i][1], t.v[i][2]);
    auto for_inside = [&](auto&& f) {
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    const Vec3 p{double(i), double(j), double(k)};
                    double b[4];
                    b[0] = signed_volume(p, P[1], P[2], P[3]) / vol;
                    b[1] = signed_volume(P[0], p, P[2], P[3]) / vol;
                    b[2] = signed_volume(P[0], P[1], p, P[3]) / vol;
                    b[3] = 1 - b[0] - b[1] - b[2];
                    if (b[0] < -1e-9 || b[1] < -1e-9 || b[2] < -1e-9 || b[3] < -1e-9) continue;
                    if (!f(g_.index(i, j, k), b)) return false;
                }
        return true;
    };
    Crossings cr;
    if (const auto v = box_verdict(lo, hi, t.finest(), for_inside, cr)) return *v;
    const double band = g_.h;
    const bool accurate = for_inside([&](std::size_t at, const double* b) {
        for (int c = 0; c < cr.n; ++c) {
            const float* f = vols_[cr.at[c].w].samples;
            const double interp = b[0] * f[corner[0]] + b[1] * f[corner[1]] + b[2] * f[corner[2]] + b[3] * f[corner[3]];
            if (!within_tolerance(cr.at[c], interp, f[at], band)) return false;
        }
        return true;
    });
    return accurate ? CellVerdict::Keep : CellVerdict::Refine;
}

// The part of the verdict read from the samples of the box [lo, hi] (the
// tet's or cube's bounding box): everything but the interpolation test, or
// nothing and the levels crossing the box, with their tolerances, for it.
// for_inside(f) calls f(sample index, ...) for the box's points that lie in
// the tet or cube, while f returns true.
template <class ForInside>
std::optional<CellVerdict> Mesher::box_verdict(const int* lo, const int* hi, bool finest, ForInside&& for_inside,
                                               Crossings& cr) const {
    bool material = false, near = false, crossed = false;
    double tol = INFINITY;
    cr.n = 0;
    for (int w = 0; w < nvol_; ++w) {
        const VolumeInfo& vi = vols_[w];
        double mn = INFINITY, mx = -INFINITY;
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    double x = vi.samples[g_.index(i, j, k)];
                    mn = std::min(mn, x), mx = std::max(mx, x);
                }
        const double margin = vi.eps + (opt_.warp > 0 ? 0.5 * (mx - mn) : 0.0);
        bool here = false;
        for (std::size_t l = 0; l < vi.levels.size(); ++l) {
            const double L = vi.levels[l];
            if (L >= mn - vi.eps && L <= mx + vi.eps) {
                here = true, tol = std::min(tol, vi.level_accuracy[l]);
                if (cr.n == static_cast<int>(cr.at.size())) return CellVerdict::Refine;
                cr.at[cr.n++] = {w, L, vi.level_accuracy[l]};
            }
            if (L >= mn - margin && L <= mx + margin) near = true;
        }
        if (here) {
            crossed = true;
        } else if (substance_key(w, range_of(w, mn)) >= 0) {
            material = true;
            if (vi.sv->ranges[range_of(w, mn)].substance.is_procedural()) return CellVerdict::Refine;
        }
    }
    if (!crossed) {
        // a finest tet is kept whatever the reason
        if (finest && (material || near)) return CellVerdict::Keep;
        if (close_to_fine_level(lo, hi)) return finest ? CellVerdict::Keep : CellVerdict::Refine;
        if (material) return CellVerdict::Keep;
        // air near a level: only its lattice-spacing tets are needed (the
        // stars of the vertices warping may move)
        if (near) return CellVerdict::Refine;
        return CellVerdict::Drop;
    }
    if (finest || !(tol > 0)) return CellVerdict::Refine;
    // Materials with an accuracy of their own: the strictest of those met in
    // the tet holds every level crossing it (the interface between two
    // volumes' materials is a level of the higher one only).
    if (material_accuracy_) {
        std::array<MaterialId, 8> seen;
        int nseen = 0;
        bool several = false;
        for_inside([&](std::size_t at, const auto&...) {
            const MaterialId m = sample_material(at);
            if (std::find(seen.begin(), seen.begin() + nseen, m) == seen.begin() + nseen) {
                if (nseen == static_cast<int>(seen.size())) return false;
                seen[nseen++] = m;
            }
            several = nseen > 1;
            return true;
        });
        double mt = INFINITY;
        if (several)
            for (int s = 0; s < nseen; ++s)
                if (seen[s] >= 0 && mt_[seen[s]].accuracy >= 0) mt = std::min(mt, mt_[seen[s]].accuracy);
        if (!(mt > 0)) return CellVerdict::Refine;
        for (int c = 0; c < cr.n; ++c) cr.at[c].tol = std::min(cr.at[c].tol, mt);
    }
    return std::nullopt;
}

// The interpolation test at one sample: true unless the interpolant's
// value `interp` there strays from the sample `f` by more than the level's
// tolerance, where either lies within `band` (plus the tolerance) of the
// level -- errors far from the level move no interface.
bool Mesher::within_tolerance(const Crossing& c, double interp, double f, double band) const {
    const double L = c.level;
    if (std::min(std::abs(interp - L), std::abs(f - L)) > band + c.tol) return true;
    return std::abs(interp - f) <= c.tol;
}

// BCC band: a level that must stay fine (accuracy 0) within one cell of a
// tet's bounding box [lo, hi] makes the tet fine too, so the cells the
// level crosses and their face neighbours are fine and become BCC cells
// (generate_adaptive_tets), the crossed cells' faces all BCC faces. (Two
// cells until session 9, when BCC cells next to coarser tets became
// possible; one cell keeps the same interfaces.)
bool Mesher::close_to_fine_level(const int* lo, const int* hi) const {
    if (!opt_.adaptive_bcc) return false;
    int dlo[3], dhi[3];
    const int n[3] = {g_.nx, g_.ny, g_.nz};
    for (int a = 0; a < 3; ++a) dlo[a] = std::max(0, lo[a] - 1), dhi[a] = std::min(n[a] - 1, hi[a] + 1);
    for (int w = 0; w < nvol_; ++w) {
        const VolumeInfo& vi = vols_[w];
        bool any = false;
        for (std::size_t l = 0; l < vi.levels.size(); ++l) any = any || !(vi.level_accuracy[l] > 0);
        if (!any) continue;
        double mn = INFINITY, mx = -INFINITY;
        for (int k = dlo[2]; k <= dhi[2]; ++k)
            for (int j = dlo[1]; j <= dhi[1]; ++j)
                for (int i = dlo[0]; i <= dhi[0]; ++i) {
                    const double x = vi.samples[g_.index(i, j, k)];
                    mn = std::min(mn, x), mx = std::max(mx, x);
                }
        for (std::size_t l = 0; l < vi.levels.size(); ++l)
            if (!(vi.level_accuracy[l] > 0) && vi.levels[l] >= mn - vi.eps && vi.levels[l] <= mx + vi.eps) return true;
    }
    return false;
}

// The material the mesher gives lattice point `at` (kNoMaterial for air or
// a procedural substance), read from its samples as assign_tags reads a tet.
MaterialId Mesher::sample_material(std::size_t at) const {
    for (int w = 0; w < nvol_; ++w) {
        const int r = range_of(w, static_cast<double>(vols_[w].samples[at]));
        if (substance_key(w, r) < 0) continue;
        bool cavity = false;
        for (int u = first_wrapped(w); u < w && !cavity; ++u) cavity = in_cavity(u, vols_[u].samples[at]);
        if (!cavity) return vols_[w].sv->ranges[r].substance.material;
    }
    return kNoMaterial;
}

// The value of volume w at the centre of cell (i, j, k), for the BCC
// lattice's centres (uniform and in the adaptive band): the tricubic
// interpolant at the midpoint (weights (-1, 9, 9, -1) / 16 per axis),
// limited to the corners' range, so the centre crosses no level its corners
// don't; trilinear at the lattice's boundary and where the 4x4x4 stencil
// holds a sample clamped from a sampler's far field (+-inf beyond its
// band), where the cubic would overshoot wildly.
double Mesher::centre_value(int i, int j, int k, int w) const {
    const VolumeInfo& vi = vols_[w];
    double sum = 0, lo = INFINITY, hi = -INFINITY;
    for (int q = 0; q < 8; ++q) {
        const double x = vi.samples[g_.index(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1))];
        sum += x, lo = std::min(lo, x), hi = std::max(hi, x);
    }
    if (!(i > 0 && j > 0 && k > 0 && i + 2 < g_.nx && j + 2 < g_.ny && k + 2 < g_.nz)) return sum / 8;
    static const double W[4] = {-1.0 / 16, 9.0 / 16, 9.0 / 16, -1.0 / 16};
    double c3 = 0;
    for (int c = 0; c < 4; ++c)
        for (int b = 0; b < 4; ++b)
            for (int a = 0; a < 4; ++a) {
                const std::size_t at = g_.index(i - 1 + a, j - 1 + b, k - 1 + c);
                if (!vi.clamped.empty() && !(vi.samples[at] == vi.sv->values[at])) return sum / 8;
                c3 += W[a] * W[b] * W[c] * vi.samples[at];
            }
    return std::clamp(c3, lo, hi);
}

void Mesher::generate_adaptive_tets() {
    AdaptiveLattice kind = opt_.adaptive_lattice;
    if (kind == AdaptiveLattice::Auto) {
        bool coarsened = false;
        for (const VolumeInfo& vi : vols_)
            for (double a : vi.level_accuracy) coarsened = coarsened || a > 0;
        kind = coarsened ? AdaptiveLattice::Octree : AdaptiveLattice::Bisection;
    }
    if (opt_.adaptive_bcc && kind == AdaptiveLattice::Octree) {
        st_.adaptive_lattice = AdaptiveLattice::Octree;
        return generate_octree_tets();
    }
    st_.adaptive_lattice = AdaptiveLattice::Bisection;
    GradedLatticeOptions go;
    go.coarsest_level = opt_.adaptive_levels;
    GradedLatticeStats gs;
    std::vector<Tet> tets = graded_lattice_tets(
        g_.nx, g_.ny, g_.nz, [&](const LatticeTet& t) { return adaptive_verdict(t); }, go, &gs);
    if (opt_.adaptive_bcc) {
        // every cell whose six Kuhn tets are there: the cells a level
        // crosses and their face neighbours (a level between two cell
        // centres crosses their BCC edge, as in the uniform lattice), and the
        // other fine cells the grading leaves around them, whose Kuhn tets
        // (radius ratio 0.717, against the BCC tets' 0.949) were half the
        // tets on the nested spheres at 96 cells
        add_centres(detail::make_bcc_band(g_.nx, g_.ny, g_.nz, tets, [](int, int, int) { return true; }, G_));
    }
    chunk_lattice_tets(tets);
}

// The octree's predicate: adaptive_verdict's rules on the cube, the
// interpolation test on the BCC tets the cube would have with neighbours of
// its size (the centres of cubes of 2 cells or more are lattice points, with
// exact samples; on the lattice's boundary, the centre over the face's
// fan). Where the neighbours differ in size the tets do too (fans, quarter
// faces), so this is the lattice's interpolant up to the grading.
CellVerdict Mesher::octree_verdict(const OctreeCell& c) const {
    const int s = 1 << c.level;
    const int lo[3] = {c.lo[0], c.lo[1], c.lo[2]}, hi[3] = {c.lo[0] + s, c.lo[1] + s, c.lo[2] + s};
    auto for_inside = [&](auto&& f) {
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i)
                    if (!f(g_.index(i, j, k))) return false;
        return true;
    };
    Crossings cr;
    if (const auto v = box_verdict(lo, hi, c.level == 0, for_inside, cr)) return *v;
    const int h = s / 2;
    const int cc[3] = {lo[0] + h, lo[1] + h, lo[2] + h};
    const int n[3] = {g_.nx, g_.ny, g_.nz};
    const double band = g_.h;
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) {
                const int d[3] = {i - cc[0], j - cc[1], k - cc[2]};
                if (!d[0] && !d[1] && !d[2]) continue;  // the centre: a sample
                // the pyramid (axis a, side sa) and its BCC tet (edge along
                // axis e2 at side sb of axis e1) holding the point
                int a = 0;
                for (int x = 1; x < 3; ++x)
                    if (std::abs(d[x]) > std::abs(d[a])) a = x;
                const int b1 = (a + 1) % 3, b2 = (a + 2) % 3;
                const int e1 = std::abs(d[b1]) >= std::abs(d[b2]) ? b1 : b2, e2 = e1 == b1 ? b2 : b1;
                const int sa = d[a] >= 0 ? 1 : -1, sb = d[e1] >= 0 ? 1 : -1;
                const double x = double(std::abs(d[a])), y = double(std::abs(d[e1])), z = double(d[e2]);
                int pA[3] = {cc[0], cc[1], cc[2]}, pB[3], pN[3] = {cc[0], cc[1], cc[2]};
                pA[a] += sa * h, pA[e1] += sb * h;
                for (int q = 0; q < 3; ++q) pB[q] = pA[q];
                pA[e2] -= h, pB[e2] += h;
                pN[a] += sa * s;
                const bool inside = pN[a] >= 0 && pN[a] < n[a];
                if (!inside) pN[a] -= sa * h;  // the face's centre: the boundary's fan
                const double wB = (y + z) / (2 * h), wA = (y - z) / (2 * h);
                const double wN = inside ? (x - y) / (2 * h) : (x - y) / h;
                const double wC = 1 - wN - wA - wB;
                const std::size_t at = g_.index(i, j, k), iC = g_.index(cc[0], cc[1], cc[2]);
                const std::size_t iA = g_.index(pA[0], pA[1], pA[2]), iB = g_.index(pB[0], pB[1], pB[2]);
                const std::size_t iN = g_.index(pN[0], pN[1], pN[2]);
                for (int q = 0; q < cr.n; ++q) {
                    const float* f = vols_[cr.at[q].w].samples;
                    const double interp = wC * f[iC] + wN * f[iN] + wA * f[iA] + wB * f[iB];
                    if (!within_tolerance(cr.at[q], interp, f[at], band)) return CellVerdict::Refine;
                }
            }
    return CellVerdict::Keep;
}

void Mesher::generate_octree_tets() {
    OctreeLatticeOptions oo;
    oo.coarsest_level = opt_.adaptive_levels;
    OctreeLattice lat = octree_bcc_lattice(
        g_.nx, g_.ny, g_.nz, [&](const OctreeCell& c) { return octree_verdict(c); }, G_, oo);
    add_centres(lat.centres);
    chunk_lattice_tets(lat.tets);
}

// The centres of BCC cells (cells[r] has id G_ + r), with tricubic values.
void Mesher::add_centres(const std::vector<std::array<int, 3>>& cells) {
    if (static_cast<std::size_t>(G_) + cells.size() >= static_cast<std::size_t>(INT32_MAX) / 2)
        throw RuntimeError(ErrorKind::Resource, "the adaptive lattice needs more than 2^30 vertices; lower the resolution");
    npos_.resize(cells.size());
    nval_.resize(cells.size() * nvol_);
    tbb::parallel_for(std::size_t(0), cells.size(), [&](std::size_t r) {
        const auto& c = cells[r];
        npos_[r] = g_.point(c[0], c[1], c[2]) + Vec3{0.5 * g_.h, 0.5 * g_.h, 0.5 * g_.h};
        for (int w = 0; w < nvol_; ++w) nval_[r * nvol_ + w] = centre_value(c[0], c[1], c[2], w);
    });
    if (opt_.warp_centres) warpable_ = G_ + static_cast<int32_t>(cells.size());
}

void Mesher::chunk_lattice_tets(std::vector<Tet>& tets) {
    // The memory budget (LatticeOptions::max_memory), on the lattice's tets
    // with the BCC cells', which replace a cell's 6 Kuhn tets by up to 12
    const double bytes = static_cast<double>(tets.size()) * kBytesPerLatticeTet;
    if (opt_.max_memory > 0 && bytes > static_cast<double>(opt_.max_memory))
        throw RuntimeError(ErrorKind::Resource,
                           "the adaptive lattice has " + std::to_string(tets.size()) + " tets, which need about " +
                               format_bytes(bytes) + " to cut, more than --max-memory " +
                               format_bytes(static_cast<double>(opt_.max_memory)) +
                               "; raise `accuracy`, lower --resolution or raise --max-memory");
    // chunks of consecutive tets (the generator's order is deterministic)
    const std::size_t per = 1 << 15;
    chunks_.assign(std::max<std::size_t>(1, (tets.size() + per - 1) / per), TetChunk{});
    tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
        std::size_t a = c * per, b = std::min(tets.size(), a + per);
        TetChunk& ch = chunks_[c];
        ch.tets.reserve((b - a) + (b - a) / 4);
        ch.tag.reserve((b - a) + (b - a) / 4);
        ch.tets.assign(tets.begin() + static_cast<std::ptrdiff_t>(a), tets.begin() + static_cast<std::ptrdiff_t>(b));
        ch.tag.assign(b - a, -1);
    });
    st_.lattice_tets = tets.size();
}

template <class Make>
void Mesher::add_vertices(const std::vector<uint64_t>& keys, Make&& make) {
    std::size_t first = npos_.size();
    if (static_cast<std::size_t>(G_) + first + keys.size() >= static_cast<std::size_t>(INT32_MAX))
        throw RuntimeError(ErrorKind::Resource, "the model needs more than 2^31 vertices; lower the resolution");
    npos_.resize(first + keys.size());
    nval_.resize((first + keys.size()) * nvol_);
    tbb::parallel_for(std::size_t(0), keys.size(), [&](std::size_t r) {
        make(keys[r], npos_[first + r], &nval_[(first + r) * nvol_]);
    });
    st_.crossing_vertices += keys.size();
}

void Mesher::interpolate(int32_t a, int32_t b, double t, Vec3& p, double* vals) const {
    const Vec3 pa = position(a), pb = position(b);
    p = pa + (pb - pa) * t;
    for (int u = 0; u < nvol_; ++u) {
        const double xa = value(a, u), xb = value(b, u);
        vals[u] = xa + (xb - xa) * t;
    }
}

int32_t Mesher::append_on_edge(int32_t a, int32_t b, double t) {
    if (static_cast<std::size_t>(num_vertices()) + 1 >= static_cast<std::size_t>(INT32_MAX))
        throw RuntimeError(ErrorKind::Resource, "the model needs more than 2^31 vertices; lower the resolution");
    Vec3 p;
    const std::size_t base = nval_.size();
    nval_.resize(base + nvol_);
    interpolate(a, b, t, p, &nval_[base]);
    npos_.push_back(p);
    return num_vertices() - 1;
}

void Mesher::cut_level(int w, double level) {
    int32_t nv = num_vertices();
    // room for the vertices the warps and cuts add, so cls_ is not regrown
    if (cls_.capacity() < static_cast<std::size_t>(nv) + nv / 8) reserve_room(cls_, static_cast<std::size_t>(nv) + nv / 2);
    cls_.resize(nv);
    tbb::parallel_for(int32_t(0), nv, [&](int32_t v) {
        int8_t c;
        double x = value(v, w);
        const double eps = vols_[w].eps;
        c = x < level - eps ? -1 : (x > level + eps ? 1 : 0);
        if (c != 0 && opt_.skip_claimed)
            for (int u = 0; u < w && c != 0; ++u) {
                double y = value(v, u);
                // a volume that w wraps claims everything inside its surface, cavities included
                if (u >= first_wrapped(w) && y < vols_[u].envelope_top - vols_[u].eps) c = 0;
                for (const auto& iv : vols_[u].claims)
                    if (y > iv.first + vols_[u].eps && y < iv.second - vols_[u].eps) c = 0;
            }
        cls_[v] = c;
    });
    if (opt_.warp > 0) warp_level(w, level);
    nv = num_vertices();
    std::vector<uint64_t> keys = detail::collect_crossing_edges(chunks_, cls_.data());
    int32_t first = nv;
    add_vertices(keys, [&](uint64_t key, Vec3& p, double* vals) {
        int32_t a = detail::key_lo(key), b = detail::key_hi(key);
        double va = value(a, w), vb = value(b, w);
        // Kept off the endpoints even for huge or infinite samples (a far-field
        // value of 1e30 would otherwise put the crossing on a vertex).
        double t = (level - va) / (vb - va);
        t = (t >= kMinT) ? std::min(t, 1.0 - kMinT) : kMinT;
        interpolate(a, b, t, p, vals);
        vals[w] = level;
    });
    detail::cut_chunks(chunks_, cls_.data(), keys, first, progress_.get());
    ++st_.levels_cut;
}

void Mesher::warp_level(int w, double level) {
    detail::WarpAccess acc;
    acc.warpable_below = warpable_;
    acc.position = [&](int32_t v) { return position(v); };
    acc.crossing = [&](int32_t a, int32_t b) {
        const double va = value(a, w);
        return (level - va) / (value(b, w) - va);
    };
    acc.add_vertex = [&](int32_t a, int32_t b, double t) {
        const int32_t id = append_on_edge(a, b, t);
        nval_[static_cast<std::size_t>(id - G_) * nvol_ + w] = level;
        return id;
    };
    acc.keeps_other_levels = [&](int32_t a, int32_t b, double t) { return keeps_levels(a, b, t, w, level); };
    if (opt_.skip_claimed && w > 0)
        acc.in_region = [&](const detail::TetChunk& ch, std::size_t i) { return !claimed_above(w, ch.tets[i]); };
    if (opt_.slide) {
        acc.slidable = [](int32_t) { return true; };
        acc.edge_in_interfaces = [&](int32_t v, int32_t, const auto& others) { return edge_in_levels(v, others, w, level); };
    }
    detail::WarpStats ws = detail::warp_to_cut(chunks_, cls_, opt_.warp, acc);
    count_warps(ws);
}

// Warping before a procedural cut (material m against the rest): the
// crossings are located by bisection first, lattice vertices within
// LatticeOptions::warp of one move onto it and become boundary vertices
// between m and the material beyond (fmat / pairs grow with them).
template <class Locate>
void Mesher::warp_procedural(int32_t tag, int32_t m, Locate&& locate, std::vector<int32_t>& fmat,
                             std::vector<std::pair<int32_t, int32_t>>& pairs) {
    std::vector<uint64_t> keys = detail::collect_crossing_edges(chunks_, cls_.data());
    std::vector<double> frac(keys.size());
    std::vector<int32_t> other(keys.size());
    tbb::parallel_for(std::size_t(0), keys.size(), [&](std::size_t r) {
        frac[r] = locate(detail::key_lo(keys[r]), detail::key_hi(keys[r]), &other[r]);
    });
    auto find = [&](int32_t a, int32_t b) {
        auto it = std::lower_bound(keys.begin(), keys.end(), detail::edge_key(a, b));
        return static_cast<std::size_t>(it - keys.begin());
    };
    detail::WarpAccess acc;
    acc.warpable_below = warpable_;
    acc.position = [&](int32_t v) { return position(v); };
    acc.crossing = [&](int32_t a, int32_t b) {
        const std::size_t r = find(a, b);
        return a < b ? frac[r] : 1.0 - frac[r];
    };
    acc.add_vertex = [&](int32_t a, int32_t b, double t) {
        const int32_t id = append_on_edge(a, b, t);
        fmat.push_back(kCrossF);
        pairs.push_back({m, other[find(a, b)]});
        return id;
    };
    acc.keeps_other_levels = [&](int32_t a, int32_t b, double t) { return keeps_levels(a, b, t, -1, NAN); };
    if (opt_.slide) {
        acc.slidable = [&](int32_t v) { return v < slidable_below_; };
        acc.edge_in_interfaces = [&](int32_t v, int32_t, const auto& others) { return edge_in_levels(v, others, -1, NAN); };
    }
    acc.in_region = [tag](const detail::TetChunk& ch, std::size_t i) { return ch.tag[i] == tag; };
    count_warps(detail::warp_to_cut(chunks_, cls_, opt_.warp, acc));
}

void Mesher::count_warps(const detail::WarpStats& ws) {
    st_.warp_candidates += ws.candidates;
    st_.warped += ws.warped;
    st_.warp_refused_pinch += ws.refused_pinch;
    st_.warp_refused_inversion += ws.refused_inversion;
    st_.warp_refused_incomplete += ws.refused_incomplete;
    st_.warp_refused_other_level += ws.refused_other_level;
}

// Moving vertex a to a + t (b - a) keeps it on the same side of every range
// bound of every volume (but level `level` of volume w, the one it warps to),
// and on every bound it is on (b is on it too: the edge lies in that level
// set, exactly so in the interpolated values).
bool Mesher::keeps_levels(int32_t a, int32_t b, double t, int w, double level) const {
        for (int u = 0; u < nvol_; ++u) {
            const double xa = value(a, u), x = xa + (value(b, u) - xa) * t;
            // same strict side of every other bound before and after (a
            // vertex "on" a bound, within eps, stays where it is: the cut
            // at that bound passed through it)
            const double e = vols_[u].eps;
            auto side = [&](double y, double l) { return y < l - e ? -1 : (y > l + e ? 1 : 0); };
            for (double l : vols_[u].bounds) {
                if (u == w && l == level) continue;
                const int s0 = side(xa, l);
                // on that bound: only along an edge lying in it (a slide)
                if (s0 == 0 ? side(value(b, u), l) != 0 : s0 != side(x, l)) return false;
            }
        }
        return true;
}

// An edge from v lies in every bound v is on (but `level` of volume w): for
// each, among the tets around the edge (their other two vertices in
// `others`) some lie strictly below and some strictly above it.
bool Mesher::edge_in_levels(int32_t v, const std::vector<std::array<int32_t, 2>>& others, int w, double level) const {
    for (int q = 0; q < nvol_; ++q) {
        const double e = vols_[q].eps;
        auto side = [&](double y, double l) { return y < l - e ? -1 : (y > l + e ? 1 : 0); };
        const double xv = value(v, q);
        for (double l : vols_[q].bounds) {
            if ((q == w && l == level) || side(xv, l) != 0) continue;
            bool below = false, above = false;
            for (const auto& o : others) {
                const int s = side(value(o[0], q), l) + side(value(o[1], q), l);
                below = below || s < 0;
                above = above || s > 0;
            }
            if (!below || !above) return false;
        }
    }
    return true;
}

void Mesher::assign_tags() {
    tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
        TetChunk& ch = chunks_[c];
        for (std::size_t i = 0; i < ch.tets.size(); ++i) {
            int32_t tag = -1;
            for (int w = 0; w < nvol_; ++w) {
                int r = tet_range(w, ch.tets[i]);
                if (substance_key(w, r) < 0) continue;
                bool cavity = false;
                for (int u = first_wrapped(w); u < w && !cavity; ++u) cavity = in_cavity(u, tet_value(u, ch.tets[i]));
                if (!cavity) {
                    tag = vols_[w].range_offset + r;
                    break;
                }
            }
            ch.tag[i] = tag;
        }
        if (progress_) progress_->advance();
    });
}

// Subdivides the tets of one procedural range along the boundaries of its
// material function: for each material m it produces (in increasing order,
// all but the last), vertices are classed -1 (function gives m), +1
// (something else) or 0 (on a boundary of m, or outside the range: the cut
// never leaves it), and the tets are cut at that classification, crossings
// located on the edges by bisection of the function.
void Mesher::procedural_group(int tag) {
    const Substance& sub = range_by_tag_[tag]->substance;
    const auto& F = sub.procedural;
    int32_t nv = num_vertices();
    std::vector<std::atomic<uint8_t>> in(nv);
    tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
        const TetChunk& ch = chunks_[c];
        for (std::size_t i = 0; i < ch.tets.size(); ++i)
            if (ch.tag[i] == tag)
                for (int32_t v : ch.tets[i]) in[v].store(1, std::memory_order_relaxed);
    });
    std::vector<int32_t> fmat(nv, kNonF);
    tbb::parallel_for(int32_t(0), nv, [&](int32_t v) {
        if (in[v].load(std::memory_order_relaxed)) fmat[v] = F(position(v));
    });
    std::vector<std::atomic<uint8_t>>().swap(in);
    {
        // Features of F between two vertices of one material are lost to
        // the cuts below: find them (reading F only) so the caller can say.
        const auto t0 = std::chrono::steady_clock::now();
        ProceduralFeatureStats ps;
        static_cast<HiddenFeatures&>(ps) =
            find_hidden_features(chunks_, tag, fmat.data(), [&](int32_t v) { return position(v); }, F);
        ps.origin = range_by_tag_[tag]->origin;
        ps.function = sub.procedural_name;
        ps.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        st_.procedural_features.push_back(ps);
    }
    std::vector<int32_t> present;
    for (int32_t m : fmat)
        if (m != kNonF) present.push_back(m);
    std::sort(present.begin(), present.end());
    present.erase(std::unique(present.begin(), present.end()), present.end());
    std::vector<std::pair<int32_t, int32_t>> pairs;  // materials separated by each crossing vertex
    int32_t pair_base = num_vertices();
    for (std::size_t mi = 0; mi + 1 < present.size(); ++mi) {
        int32_t m = present[mi];
        nv = num_vertices();
        cls_.resize(nv);
        tbb::parallel_for(int32_t(0), nv, [&](int32_t v) {
            int32_t f = fmat[v];
            if (f == kNonF) cls_[v] = 0;
            else if (f == kCrossF) {
                const auto& pr = pairs[v - pair_base];
                cls_[v] = (pr.first == m || pr.second == m) ? 0 : 1;
            } else cls_[v] = (f == m) ? -1 : 1;
        });
        // The crossing on edge (a, b) by bisection of the function: the
        // fraction from a, and the material on the far side of m.
        auto locate = [&](int32_t a, int32_t b, int32_t* other_out) {
            bool a_is_m = cls_[a] < 0;
            Vec3 pm = position(a_is_m ? a : b), po = position(a_is_m ? b : a);
            double lo = 0, hi = 1;
            for (int s = 0; s < opt_.bisection_steps; ++s) {
                double mid = 0.5 * (lo + hi);
                if (F(pm + (po - pm) * mid) == m) lo = mid;
                else hi = mid;
            }
            double tm = std::clamp(0.5 * (lo + hi), opt_.procedural_margin, 1.0 - opt_.procedural_margin);
            int32_t other = F(pm + (po - pm) * hi);
            if (other == m) other = fmat[a_is_m ? b : a];
            *other_out = other;
            return a_is_m ? tm : 1.0 - tm;  // from a to b
        };
        if (opt_.warp > 0) warp_procedural(tag, m, locate, fmat, pairs);
        nv = num_vertices();
        std::vector<uint64_t> keys = detail::collect_crossing_edges(chunks_, cls_.data());
        std::vector<std::pair<int32_t, int32_t>> new_pairs(keys.size());
        std::size_t base = npos_.size();
        add_vertices(keys, [&](uint64_t key, Vec3& p, double* vals) {
            int32_t a = detail::key_lo(key), b = detail::key_hi(key);
            int32_t other = 0;
            const double t = locate(a, b, &other);
            interpolate(a, b, t, p, vals);
            std::size_t r = &p - &npos_[base];
            new_pairs[r] = {m, other};
        });
        detail::cut_chunks(chunks_, cls_.data(), keys, nv, progress_.get());
        fmat.resize(num_vertices(), kCrossF);
        pairs.insert(pairs.end(), new_pairs.begin(), new_pairs.end());
        ++st_.procedural_passes;
    }
    // Resolve the materials: any vertex with a material of its own decides
    // (after the cuts no tet has two different ones), else the centroid.
    tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
        TetChunk& ch = chunks_[c];
        for (std::size_t i = 0; i < ch.tets.size(); ++i) {
            if (ch.tag[i] != tag) continue;
            const Tet& t = ch.tets[i];
            int32_t m = kNonF;
            for (int32_t v : t)
                if (fmat[v] != kNonF && fmat[v] != kCrossF) {
                    m = fmat[v];
                    break;
                }
            if (m == kNonF) m = F((position(t[0]) + position(t[1]) + position(t[2]) + position(t[3])) * 0.25);
            ch.tag[i] = (m == kNoMaterial) ? -1 : -2 - m;
        }
    });
}

TetModel Mesher::assemble() {
    // final material per tet; -1 drops it
    std::vector<std::size_t> count(chunks_.size() + 1, 0);
    tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
        TetChunk& ch = chunks_[c];
        std::size_t n = 0;
        for (auto& tag : ch.tag) {
            if (tag >= 0) {
                MaterialId m = range_by_tag_[tag]->substance.material;
                tag = -2 - m;
            }
            if (tag <= -2) ++n;
        }
        count[c + 1] = n;
    });
    for (std::size_t c = 0; c < chunks_.size(); ++c) {
        st_.peak_tets += chunks_[c].tets.size();
        count[c + 1] += count[c];
    }
    TetModel model;
    model.materials = mt_;
    const std::size_t ntets = count.back();
    reserve_huge(model.tets, ntets);
    model.tets.resize(ntets);
    reserve_huge(model.tet_material, ntets);
    model.tet_material.resize(ntets);
    int32_t nv = num_vertices();
    std::vector<std::atomic<uint8_t>> used(nv);
    tbb::parallel_for(std::size_t(0), chunks_.size(), [&](std::size_t c) {
        TetChunk& ch = chunks_[c];
        std::size_t o = count[c];
        for (std::size_t i = 0; i < ch.tets.size(); ++i) {
            if (ch.tag[i] > -2) continue;
            model.tets[o] = ch.tets[i];
            model.tet_material[o] = -2 - ch.tag[i];
            for (int32_t v : ch.tets[i]) used[v].store(1, std::memory_order_relaxed);
            ++o;
        }
        decltype(ch.tets)(ch.tets.get_allocator()).swap(ch.tets);
        decltype(ch.tag)(ch.tag.get_allocator()).swap(ch.tag);
    });
    std::vector<TetChunk>().swap(chunks_);
    arena_.reset();  // the chunks' storage, before the model's adjacency needs room
    std::vector<int32_t> remap;
    reserve_huge(remap, static_cast<std::size_t>(nv));
    remap.assign(nv, -1);
    int32_t n = 0;
    for (int32_t v = 0; v < nv; ++v)
        if (used[v].load(std::memory_order_relaxed)) remap[v] = n++;
    std::vector<std::atomic<uint8_t>>().swap(used);
    reserve_huge(model.positions, static_cast<std::size_t>(n));
    model.positions.resize(n);
    tbb::parallel_for(int32_t(0), nv, [&](int32_t v) {
        if (remap[v] >= 0) model.positions[remap[v]] = position(v);
    });
    tbb::parallel_for(std::size_t(0), ntets, [&](std::size_t t) {
        for (auto& v : model.tets[t]) v = remap[v];
    });
    if (opt_.fit_interfaces) {
        // Every vertex a cut or a warp put on a level holds that level's
        // value exactly (append_on_edge, warp_level); one on two levels is
        // on a junction, and stays.
        std::vector<int> first_level(nvol_ + 1, 0);
        for (int w = 0; w < nvol_; ++w) {
            first_level[w + 1] = first_level[w] + static_cast<int>(vols_[w].levels.size());
            for (double L : vols_[w].levels) fit_levels_.push_back({w, L});
        }
        level_of_.assign(static_cast<std::size_t>(n), -1);
        tbb::parallel_for(int32_t(0), nv, [&](int32_t v) {
            if (remap[v] < 0) return;
            int32_t found = -1, count = 0;
            for (int w = 0; w < nvol_; ++w) {
                const double x = value(v, w);
                const auto& lv = vols_[w].levels;
                const auto it = std::lower_bound(lv.begin(), lv.end(), x);
                if (it != lv.end() && *it == x) found = first_level[w] + static_cast<int32_t>(it - lv.begin()), ++count;
            }
            if (count == 1) level_of_[remap[v]] = found;
        });
    }
    std::vector<int32_t>().swap(remap);
    std::vector<Vec3>().swap(npos_);
    std::vector<double>().swap(nval_);
    for (MaterialId m : model.tet_material)
        if (m < 0 || m >= model.materials.size())
            throw RuntimeError(ErrorKind::Internal, "material id " + std::to_string(m) + " is not in the material table");
    // the boundary's normals after the fit, which moves boundary vertices
    model.rebuild_adjacency(/*render_data=*/false);
    model.set_default_colors();
    return model;
}

// Volume w's field minus the level at p: the tricubic interpolant of the
// 4x4x4 samples around (the cubic through four points per axis, as the BCC
// centres' values), with its gradient and Hessian (xx, yy, zz, xy, xz, yz).
// NaN within a cell of the lattice's boundary and where the stencil holds a
// sample clamped from a sampler's far field (where the cubic would
// overshoot wildly).
double Mesher::level_residual(int32_t level, const Vec3& p, Vec3& gradient, double hessian[6]) const {
    const auto [w, L] = fit_levels_[static_cast<std::size_t>(level)];
    const VolumeInfo& vi = vols_[w];
    const Vec3 q = (p - g_.origin) / g_.h;
    const int n[3] = {g_.nx, g_.ny, g_.nz};
    int b[3];
    double w0[3][4], w1[3][4], w2[3][4];  // the weights and their first and second derivatives
    for (int a = 0; a < 3; ++a) {
        const double f = std::floor(q[a]);
        if (!(f >= 1 && f <= n[a] - 3)) return NAN;
        b[a] = static_cast<int>(f);
        const double t = q[a] - f;
        w0[a][0] = -t * (t - 1) * (t - 2) / 6, w0[a][1] = (t + 1) * (t - 1) * (t - 2) / 2;
        w0[a][2] = -(t + 1) * t * (t - 2) / 2, w0[a][3] = (t + 1) * t * (t - 1) / 6;
        w1[a][0] = -(3 * t * t - 6 * t + 2) / 6, w1[a][1] = (3 * t * t - 4 * t - 1) / 2;
        w1[a][2] = -(3 * t * t - 2 * t - 2) / 2, w1[a][3] = (3 * t * t - 1) / 6;
        w2[a][0] = 1 - t, w2[a][1] = 3 * t - 2, w2[a][2] = 1 - 3 * t, w2[a][3] = t;
    }
    const std::size_t row = static_cast<std::size_t>(g_.nx), slice = row * static_cast<std::size_t>(g_.ny);
    const std::size_t base = g_.index(b[0] - 1, b[1] - 1, b[2] - 1);
    const bool clamped = !vi.clamped.empty();
    // separable: along x per row, then y per slice, then z
    double v = 0, gx = 0, gy = 0, gz = 0, hxx = 0, hyy = 0, hzz = 0, hxy = 0, hxz = 0, hyz = 0;
    for (int k = 0; k < 4; ++k) {
        double v_ = 0, x_ = 0, y_ = 0, xx_ = 0, xy_ = 0, yy_ = 0;
        for (int j = 0; j < 4; ++j) {
            const std::size_t at = base + j * row + k * slice;
            const float* s = vi.samples + at;
            if (clamped)
                for (int i = 0; i < 4; ++i)
                    if (!(s[i] == vi.sv->values[at + i])) return NAN;
            double r0 = 0, r1 = 0, r2 = 0;
            for (int i = 0; i < 4; ++i) r0 += w0[0][i] * s[i], r1 += w1[0][i] * s[i], r2 += w2[0][i] * s[i];
            v_ += w0[1][j] * r0, x_ += w0[1][j] * r1, y_ += w1[1][j] * r0;
            xx_ += w0[1][j] * r2, xy_ += w1[1][j] * r1, yy_ += w2[1][j] * r0;
        }
        v += w0[2][k] * v_, gx += w0[2][k] * x_, gy += w0[2][k] * y_, gz += w1[2][k] * v_;
        hxx += w0[2][k] * xx_, hxy += w0[2][k] * xy_, hyy += w0[2][k] * yy_;
        hxz += w1[2][k] * x_, hyz += w1[2][k] * y_, hzz += w2[2][k] * v_;
    }
    const double ih = 1 / g_.h, ih2 = ih * ih;
    gradient = Vec3{gx, gy, gz} * ih;
    hessian[0] = hxx * ih2, hessian[1] = hyy * ih2, hessian[2] = hzz * ih2;
    hessian[3] = hxy * ih2, hessian[4] = hxz * ih2, hessian[5] = hyz * ih2;
    return v - L;
}

void Mesher::fit_interfaces(TetModel& model) {
    const InterfaceFitStats fs = fit_interface_vertices(
        model, level_of_,
        [this](int32_t level, const Vec3& p, Vec3& g, double h[6]) { return level_residual(level, p, g, h); });
    st_.interface_fit_candidates = fs.candidates;
    st_.interface_fit_moved = fs.moved;
    st_.interface_fit_seconds = fs.seconds;
    std::vector<int32_t>().swap(level_of_);
}

TetModel Mesher::run(LatticeStats* stats) {
    auto t0 = std::chrono::steady_clock::now();
    if (g_.nx < 2 || g_.ny < 2 || g_.nz < 2 || sc_.volumes.empty()) {
        TetModel m;
        m.materials = mt_;
        if (stats) *stats = st_;
        return m;
    }
    if (g_.size() >= static_cast<std::size_t>(INT32_MAX) / 2)
        throw RuntimeError(ErrorKind::Resource, "the lattice has " + std::to_string(g_.size()) +
                                                    " vertices, more than the mesher can index; lower the resolution");
    G_ = static_cast<int32_t>(g_.size());
    warpable_ = G_;
    setup_volumes();
    std::size_t nlevels = 0;
    for (auto& v : vols_) nlevels += v.levels.size();
    std::size_t nproc = 0;
    for (auto* r : range_by_tag_)
        if (r->substance.is_procedural()) nproc += 2;
    if (opt_.adaptive) {
        double acc = INFINITY;
        for (const VolumeInfo& vi : vols_)
            for (double a : vi.level_accuracy) acc = std::min(acc, a);
        for (MaterialId m = 0; m < mt_.size(); ++m)
            if (mt_[m].accuracy >= 0) acc = std::min(acc, mt_[m].accuracy);
        st_.min_accuracy = std::isfinite(acc) ? acc : 0.0;
        generate_adaptive_tets();
        if (opt_.progress) progress_ = std::make_unique<Progress>("meshing", chunks_.size() * (1 + nlevels + nproc));
    } else {
        const std::size_t nchunks =
            static_cast<std::size_t>(g_.nz - 1) *
            ((g_.ny - 1 + std::max(1, 4096 / (g_.nx - 1)) - 1) / std::max(1, 4096 / (g_.nx - 1)));
        if (opt_.progress) progress_ = std::make_unique<Progress>("meshing", nchunks * (2 + nlevels + nproc));
        if (opt_.kind == LatticeKind::Bcc) generate_bcc_tets();
        else generate_lattice_tets();
    }
    for (int w = 0; w < nvol_; ++w)
        for (double L : vols_[w].levels) cut_level(w, L);
    assign_tags();
    slidable_below_ = num_vertices();
    for (int tag = 0; tag < static_cast<int>(range_by_tag_.size()); ++tag)
        if (range_by_tag_[tag]->substance.is_procedural()) procedural_group(tag);
    std::vector<int8_t>().swap(cls_);
    TetModel model = assemble();
    model.lattice_spacing = g_.h;
    if (opt_.fit_interfaces) fit_interfaces(model);
    model.update_render_data();
    progress_.reset();
    st_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = st_;
    return model;
}

}  // namespace

TetModel mesh_lattice(const SampledScene& scene, const MaterialTable& materials, const LatticeOptions& options,
                      LatticeStats* stats) {
    Mesher m(scene, materials, options);
    return m.run(stats);
}

}  // namespace strata
