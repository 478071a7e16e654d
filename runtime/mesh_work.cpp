// MeshWork: the editable mesh behind improve_mesh (see mesh_work.h).
#include "runtime/mesh_work.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>

#include "runtime/errors.h"
#include "runtime/point_triangle.h"
#include "runtime/tet_index.h"
#include "runtime/tet_quality.h"

namespace strata::improve {

namespace {

constexpr int32_t kBlock = 16384;  // tets per block of the parallel passes (fixed: results do not depend on threads)

int32_t num_blocks(int32_t n) { return (n + kBlock - 1) / kBlock; }

}  // namespace

// --- construction and output -------------------------------------------------

MeshWork::MeshWork(TetModel& m, const ImproveOptions& o, bool take) : opt(o) {
    repair = opt.repair_below_dihedral_deg > 0;
    dihedral.below_deg = opt.repair_below_dihedral_deg;
    dihedral.above_deg = opt.repair_above_dihedral_deg;
    if (repair) smooth_gain = 1e-3;  // degrees
    const int32_t nt = m.num_tets();
    num_input_tets = static_cast<std::size_t>(nt);
    const int32_t nb = num_blocks(nt);

    // positive tets only: the lowest failing id is reported, whatever the threads
    const int32_t bad = tbb::parallel_reduce(
        tbb::blocked_range<int32_t>(0, nt, 4096), nt,
        [&](const tbb::blocked_range<int32_t>& r, int32_t first) {
            for (int32_t t = r.begin(); t != r.end() && t < first; ++t)
                if (!(m.tet_volume(t) > 0)) return t;
            return first;
        },
        [](int32_t a, int32_t b) { return std::min(a, b); });
    if (bad < nt)
        throw RuntimeError(ErrorKind::BadInput, "mesh improvement needs positively oriented tets; tet " +
                                                    std::to_string(bad) + " has volume " + std::to_string(m.tet_volume(bad)));

    // vertex -> tets: the model's own index (usually there already, from
    // rebuild_adjacency); face neighbours likewise
    topo_ = &m.topology();
    if (m.neighbors.size() == m.tets.size()) {
        nb0_ = &m.neighbors;
    } else {
        TetModel copy;
        copy.positions = m.positions;
        copy.tets = m.tets;
        copy.tet_material = m.tet_material;
        copy.rebuild_adjacency();
        own_nb_ = std::move(copy.neighbors);
        nb0_ = &own_nb_;
    }
    has_params = !m.tet_params.empty();
    if (take) {
        pos = std::move(m.positions);
        tets = std::move(m.tets);
        mat = std::move(m.tet_material);
        if (has_params) params = std::move(m.tet_params);
    } else {
        pos = m.positions;
        tets = m.tets;
        mat = m.tet_material;
        if (has_params) params = m.tet_params;
    }
    alive.assign(nt, 1);
    live_tets = nt;
    slot_.assign(pos.size(), -1);

    // material volumes, the total, and h
    const std::size_t nm = m.materials.size();
    material_volume0.assign(nm, 0.0);
    double total = 0;
    if (!repair) {
        // improving: one serial sum in tet order (as ever)
        std::vector<double> vols(nt);
        for (int32_t t = 0; t < nt; ++t) {
            vols[t] = volume(tets[t]);
            total += vols[t];
            if (mat[t] >= 0 && mat[t] < static_cast<int>(nm)) material_volume0[mat[t]] += vols[t];
        }
        if (opt.length_scale > 0) {
            h = opt.length_scale;
        } else if (m.lattice_spacing > 0) {
            h = m.lattice_spacing;
        } else if (nt > 0) {
            std::nth_element(vols.begin(), vols.begin() + nt / 2, vols.end());
            h = std::cbrt(6.0 * vols[nt / 2]);
        }
    } else {
        // repairing: per-block sums added in block order; h from the median
        // of a strided sample of at most 65536 tets (exact for a lattice,
        // where most tets are the h^3/6 corner tets)
        std::vector<double> sums(static_cast<std::size_t>(nb) * (nm + 1), 0.0);
        tbb::parallel_for(int32_t(0), nb, [&](int32_t b) {
            double* s = &sums[static_cast<std::size_t>(b) * (nm + 1)];
            for (int32_t t = b * kBlock; t < std::min(nt, (b + 1) * kBlock); ++t) {
                const double v = volume(tets[t]);
                s[nm] += v;
                if (mat[t] >= 0 && mat[t] < static_cast<int>(nm)) s[mat[t]] += v;
            }
        });
        for (int32_t b = 0; b < nb; ++b) {
            for (std::size_t k = 0; k < nm; ++k) material_volume0[k] += sums[b * (nm + 1) + k];
            total += sums[b * (nm + 1) + nm];
        }
        if (opt.length_scale > 0) {
            h = opt.length_scale;
        } else if (m.lattice_spacing > 0) {
            h = m.lattice_spacing;
        } else if (nt > 0) {
            const int32_t stride = std::max<int32_t>(1, nt / 65536);
            std::vector<double> sample;
            for (int32_t t = 0; t < nt; t += stride) sample.push_back(volume(tets[t]));
            std::nth_element(sample.begin(), sample.begin() + sample.size() / 2, sample.end());
            h = std::cbrt(6.0 * sample[sample.size() / 2]);
        }
    }
    material_drift.assign(nm, 0.0);
    ideal_volume = nt > 0 ? total / static_cast<double>(opt.target_tets > 0 ? opt.target_tets : nt) : 1.0;
    // above rounding noise of the determinant at this scale; tiny tets are
    // legal (the quality criterion judges them), inverted ones are not
    vol_eps = 1e-14 * h * h * h;
    tol = std::min(opt.interface_tolerance, opt.max_interface_tolerance);
    volume_tol = std::min(opt.volume_tolerance, opt.max_volume_tolerance);
    cos_normal = std::cos(opt.max_normal_change_deg * M_PI / 180.0);

    // scores (repairing: with the extreme dihedral angles, reduced per block)
    quality.resize(nt);
    if (repair) {
        std::vector<std::pair<double, double>> ext(nb, {INFINITY, -INFINITY});
        tbb::parallel_for(int32_t(0), nb, [&](int32_t b) {
            for (int32_t t = b * kBlock; t < std::min(nt, (b + 1) * kBlock); ++t) {
                const Tet& k = tets[t];
                double lo, hi;
                tet_dihedral_extremes(pos[k[0]], pos[k[1]], pos[k[2]], pos[k[3]], lo, hi);
                quality[t] = dihedral.from_extremes(lo, hi);  // positive: checked above
                ext[b].first = std::min(ext[b].first, lo);
                ext[b].second = std::max(ext[b].second, hi);
            }
        });
        input_min_dihedral = INFINITY, input_max_dihedral = -INFINITY;
        for (const auto& e : ext) input_min_dihedral = std::min(input_min_dihedral, e.first),
                                  input_max_dihedral = std::max(input_max_dihedral, e.second);
    } else {
        tbb::parallel_for(tbb::blocked_range<int32_t>(0, nt, 2048), [&](const tbb::blocked_range<int32_t>& r) {
            for (int32_t t = r.begin(); t != r.end(); ++t) quality[t] = score(tets[t]);
        });
    }
    vstamp.assign(pos.size(), 0);
    tried.assign(nt, 0);
    vertex_changed_.assign(pos.size(), 0);
    edge_failed_.assign(nt, {});
    smooth_failed_.assign(pos.size(), 0);
    smooth_failed_tol_.assign(pos.size(), 0.0);

    // The original interfaces: faces between materials and on the outer
    // boundary, each once (from its lower-id tet), named tet * 4 + face and
    // read back through interface_source; counted and listed in blocks, in order.
    const auto& nbr = *nb0_;
    auto is_iface = [&](int32_t t, int f) {
        const int32_t x = nbr[t][f];
        return x < 0 || (t < x && mat[x] != mat[t]);
    };
    std::vector<std::size_t> start(static_cast<std::size_t>(nb) + 1, 0);
    tbb::parallel_for(int32_t(0), nb, [&](int32_t b) {
        std::size_t n = 0;
        for (int32_t t = b * kBlock; t < std::min(nt, (b + 1) * kBlock); ++t)
            for (int f = 0; f < 4; ++f) n += is_iface(t, f);
        start[b + 1] = n;
    });
    for (int32_t b = 0; b < nb; ++b) start[b + 1] += start[b];
    std::vector<int64_t> ids(start[nb]);
    tbb::parallel_for(int32_t(0), nb, [&](int32_t b) {
        std::size_t i = start[b];
        for (int32_t t = b * kBlock; t < std::min(nt, (b + 1) * kBlock); ++t)
            for (int f = 0; f < 4; ++f)
                if (is_iface(t, f)) ids[i++] = static_cast<int64_t>(t) * 4 + f;
    });
    Box box = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, pos.size(), 8192), Box{},
        [&](const tbb::blocked_range<std::size_t>& r, Box b) {
            for (std::size_t v = r.begin(); v != r.end(); ++v) b.extend(pos[v]);
            return b;
        },
        [](Box a, const Box& b) {
            if (!b.empty()) a.extend(b.lo), a.extend(b.hi);
            return a;
        });
    // repairing never relaxes the tolerance: the reference needs to reach no further
    const double reach =
        (repair ? opt.interface_tolerance : std::max(opt.max_interface_tolerance, opt.interface_tolerance)) * h * 1.01;
    reference.build(
        std::move(ids), [this](int64_t id, InterfaceReference::Triangle& out) { interface_source(id, out); },
        box.empty() ? Vec3{} : box.lo, h, reach);
}

void MeshWork::interface_source(int64_t id, InterfaceReference::Triangle& out) const {
    // an input tet's face, as the input had it (input tets never change; moved vertices are remembered)
    const int32_t t = static_cast<int32_t>(id / 4);
    const int f = static_cast<int>(id % 4);
    const Tet& k = tets[t];
    std::array<int32_t, 3> v{k[kTetFaces[f][0]], k[kTetFaces[f][1]], k[kTetFaces[f][2]]};
    const int32_t x = (*nb0_)[t][f];
    if (x < 0) {
        out.label = make_label(mat[t], kNoMaterial);
    } else {
        out.label = make_label(mat[t], mat[x]);
        if (mat[t] > mat[x]) std::swap(v[1], v[2]);  // outward from the lower material
    }
    for (int i = 0; i < 3; ++i) out.p[i] = original_position(v[i]);
    out.rank = sorted3(v[0], v[1], v[2]);
}

int32_t MeshWork::make_cache(int32_t v) const {
    const int32_t i = static_cast<int32_t>(pool_.size());
    pool_.emplace_back();
    auto& l = pool_.back().star;
    const TetModel::Topology& topo = *topo_;
    if (static_cast<std::size_t>(v) + 1 < topo.offset.size())
        for (const int32_t* it = topo.begin(v); it != topo.end(v); ++it)
            if (alive[*it]) l.push_back(*it);
    slot_[v] = i;
    return i;
}

void MeshWork::give_back(TetModel& m) {
    m.positions = std::move(pos);
    m.tets = std::move(tets);
    m.tet_material = std::move(mat);
    if (has_params) m.tet_params = std::move(params);
}

namespace {
Color3 material_colour(const MaterialTable& materials, MaterialId k) {
    const Vec3 c = k >= 0 && k < materials.size() ? materials[k].color : Vec3{0.8, 0.8, 0.8};
    return {static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z)};
}
}  // namespace

void MeshWork::write(TetModel& out, const TetModel& original) const {
    std::vector<int32_t> remap(pos.size(), -1);
    for (std::size_t t = 0; t < tets.size(); ++t)
        if (alive[t])
            for (int32_t v : tets[t]) remap[v] = 0;
    int32_t nv = 0;
    for (int32_t& r : remap)
        if (r == 0) r = nv++;
    out = TetModel();
    out.materials = original.materials;
    out.positions.resize(nv);
    const bool colors = original.colors.size() == original.positions.size();
    if (colors) out.colors.resize(nv);
    for (std::size_t v = 0; v < pos.size(); ++v)
        if (remap[v] >= 0) {
            out.positions[remap[v]] = pos[v];
            if (colors)
                out.colors[remap[v]] = v < original.colors.size()
                                           ? original.colors[v]
                                           : material_colour(original.materials, new_vertex_material[v - original.colors.size()]);
        }
    for (std::size_t t = 0; t < tets.size(); ++t) {
        if (!alive[t]) continue;
        out.tets.push_back({remap[tets[t][0]], remap[tets[t][1]], remap[tets[t][2]], remap[tets[t][3]]});
        out.tet_material.push_back(mat[t]);
        if (has_params) out.tet_params.push_back(params[t]);
    }
    out.rebuild_adjacency();
    if (!colors) out.set_default_colors();
}

void MeshWork::write_in_place(TetModel& m) {
    const int32_t n0 = static_cast<int32_t>(num_input_tets);
    const int32_t total = static_cast<int32_t>(tets.size());
    // final order (final id -> work id): surviving input tets in order, new
    // ones in the holes, then at the end. order[i] >= i throughout, so the
    // arrays can be compacted in place going up.
    std::vector<int32_t> order;
    order.reserve(static_cast<std::size_t>(live_tets));
    int32_t next_new = n0;
    auto take_new = [&]() -> int32_t {
        while (next_new < total && !alive[next_new]) ++next_new;
        return next_new < total ? next_new++ : -1;
    };
    for (int32_t t = 0; t < n0; ++t) {
        if (alive[t]) {
            order.push_back(t);
        } else if (int32_t x = take_new(); x >= 0) {
            order.push_back(x);
        }
    }
    for (int32_t x = take_new(); x >= 0; x = take_new()) order.push_back(x);
    const int32_t nf = static_cast<int32_t>(order.size());
    std::vector<int32_t> slot(total, -1);  // work id -> final id
    for (int32_t i = 0; i < nf; ++i) slot[order[i]] = i;

    // Neighbours change only for new tets and input tets next to a removed
    // one ("redo"). A redo tet's face either still has its input neighbour
    // (alive, not redo: kept) or is matched among the redo tets' faces by
    // its vertices; unmatched faces are on the outer boundary.
    const auto& nb0 = *nb0_;
    std::vector<char> redo(total, 0);
    for (int32_t t = 0; t < n0; ++t)
        if (!alive[t])
            for (int32_t x : nb0[t])
                if (x >= 0 && alive[x]) redo[x] = 1;
    for (int32_t t = n0; t < total; ++t) redo[t] = alive[t];
    struct FaceKey {
        std::array<int32_t, 3> key;
        int32_t tet;  // final id
        int f;
        bool operator<(const FaceKey& o) const { return key != o.key ? key < o.key : tet != o.tet ? tet < o.tet : f < o.f; }
    };
    std::vector<FaceKey> open;
    std::vector<std::pair<int32_t, std::array<int32_t, 4>>> redo_nb;  // (final id, neighbours)
    for (int32_t i = 0; i < nf; ++i) {
        const int32_t t = order[i];
        if (!redo[t]) continue;
        std::array<int32_t, 4> n{kNoNeighbor, kNoNeighbor, kNoNeighbor, kNoNeighbor};
        const Tet& k = tets[t];
        for (int f = 0; f < 4; ++f) {
            if (t < n0) {
                const int32_t x = nb0[t][f];
                if (x >= 0 && alive[x] && !redo[x]) {
                    n[f] = slot[x];
                    continue;
                }
            }
            open.push_back({sorted3(k[kTetFaces[f][0]], k[kTetFaces[f][1]], k[kTetFaces[f][2]]), i, f});
        }
        redo_nb.push_back({i, n});
    }
    std::sort(open.begin(), open.end());
    {
        // final id -> index in redo_nb (redo_nb is in final order)
        auto find = [&](int32_t i) {
            return std::lower_bound(redo_nb.begin(), redo_nb.end(), i,
                                    [](const auto& e, int32_t x) { return e.first < x; });
        };
        for (std::size_t a = 0; a + 1 < open.size();) {
            if (open[a].key == open[a + 1].key) {
                find(open[a].tet)->second[open[a].f] = open[a + 1].tet;
                find(open[a + 1].tet)->second[open[a + 1].f] = open[a].tet;
                std::size_t b = a + 2;
                while (b < open.size() && open[b].key == open[a].key) ++b;
                a = b;
            } else {
                ++a;
            }
        }
    }

    // vertices still used (collapses free some); vmap[v] <= v
    std::vector<char> used(pos.size(), 0);
    for (int32_t t : order)
        for (int32_t v : tets[t]) used[v] = 1;
    std::vector<int32_t> vmap(pos.size(), -1);
    int32_t nv = 0;
    for (std::size_t v = 0; v < pos.size(); ++v)
        if (used[v]) vmap[v] = nv++;
    const bool compact = nv != static_cast<int32_t>(pos.size());

    // compact in place, going up
    auto& nbr = m.neighbors;  // == nb0 unless the model had none
    if (nb0_ != &m.neighbors) nbr = own_nb_;
    nbr.resize(std::max<std::size_t>(nbr.size(), static_cast<std::size_t>(nf)));
    std::size_t r = 0;
    for (int32_t i = 0; i < nf; ++i) {
        const int32_t t = order[i];
        if (r < redo_nb.size() && redo_nb[r].first == i) {
            nbr[i] = redo_nb[r++].second;
        } else {
            const std::array<int32_t, 4> old = nbr[t];
            for (int f = 0; f < 4; ++f) nbr[i][f] = old[f] < 0 ? kNoNeighbor : slot[old[f]];
        }
        Tet k = tets[t];
        if (compact)
            for (int32_t& v : k) v = vmap[v];
        tets[i] = k;
        mat[i] = mat[t];
        if (has_params) params[i] = params[t];
    }
    nbr.resize(nf);
    tets.resize(nf);
    mat.resize(nf);
    if (has_params) params.resize(nf);
    // vertices made by edge splits take their material's colour, as
    // set_default_colors would give them (all their tets are of it)
    if (!new_vertex_material.empty() && m.colors.size() + new_vertex_material.size() == pos.size())
        for (MaterialId k : new_vertex_material) m.colors.push_back(material_colour(m.materials, k));
    const bool colors = m.colors.size() == pos.size();
    if (compact) {
        for (std::size_t v = 0; v < pos.size(); ++v)
            if (vmap[v] >= 0) {
                pos[vmap[v]] = pos[v];
                if (colors) m.colors[vmap[v]] = m.colors[v];
            }
        pos.resize(nv);
        if (colors) m.colors.resize(nv);
    }
    give_back(m);
    m.invalidate_index();
    m.rebuild_boundary();
    if (!colors) m.set_default_colors();
}

// --- editing -------------------------------------------------------------------

double MeshWork::score(const Tet& t) const {
    if (repair) return dihedral.score(pos[t[0]], pos[t[1]], pos[t[2]], pos[t[3]]);
    return tet_quality(pos[t[0]], pos[t[1]], pos[t[2]], pos[t[3]], ideal_volume, opt.alpha);
}

int32_t MeshWork::add_tet(const Tet& t, MaterialId m, const TetParams* p) {
    const int32_t id = static_cast<int32_t>(tets.size());
    // the stars of t's vertices are made before t joins them
    for (int32_t v : t) cache(v);
    tets.push_back(t);
    mat.push_back(m);
    alive.push_back(1);
    quality.push_back(score(t));
    tried.push_back(0);
    edge_failed_.push_back({});
    if (has_params) params.push_back(p ? *p : TetParams{});
    for (int32_t v : t) {
        VertexCache& c = cache(v);
        c.star.push_back(id);
        star_changed(c, v);
    }
    if (log_touched) changed.push_back(id);
    ++live_tets;
    return id;
}

void MeshWork::kill_tet(int32_t t) {
    for (int32_t v : tets[t]) cache(v);  // made while t is still alive, then t leaves
    alive[t] = 0;
    for (int32_t v : tets[t]) {
        VertexCache& c = cache(v);
        c.star.erase(std::find(c.star.begin(), c.star.end(), t));
        star_changed(c, v);
    }
    --live_tets;
}

void MeshWork::touch_tet(const Tet& t) {
    for (int32_t v : t) {
        if (log_touched && vstamp[v] != clock) touched.push_back(v);
        vstamp[v] = clock;
    }
}

void MeshWork::touch_star(int32_t v) {
    if (log_touched && vstamp[v] != clock) touched.push_back(v);
    vstamp[v] = clock;
    for (int32_t t : star(v)) touch_tet(tets[t]);
}

bool MeshWork::clean(int32_t t) const {
    if (tried[t] == 0) return false;
    for (int32_t v : tets[t])
        if (vstamp[v] > tried[t]) return false;
    return true;
}

// --- queries --------------------------------------------------------------------

void MeshWork::star_faces(int32_t v, std::vector<StarFace>& out) const {
    // Every face here contains v: key it by its other two vertices (one
    // 64-bit compare per sort step).
    struct Entry {
        uint64_t key;
        int32_t t;
        int f;
    };
    thread_local std::vector<Entry> e;
    e.clear();
    for (int32_t t : star(v)) {
        const Tet& k = tets[t];
        for (int f = 0; f < 4; ++f) {
            if (k[f] == v) continue;  // face f is opposite vertex f
            int32_t o[2], n = 0;
            for (int i = 0; i < 3; ++i)
                if (k[kTetFaces[f][i]] != v) o[n++] = k[kTetFaces[f][i]];
            if (o[0] > o[1]) std::swap(o[0], o[1]);
            e.push_back({(static_cast<uint64_t>(static_cast<uint32_t>(o[0])) << 32) | static_cast<uint32_t>(o[1]), t, f});
        }
    }
    std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.key != b.key ? a.key < b.key : a.t < b.t; });
    out.clear();
    for (std::size_t i = 0; i < e.size();) {
        StarFace s;
        const Tet& k = tets[e[i].t];
        s.v = {k[kTetFaces[e[i].f][0]], k[kTetFaces[e[i].f][1]], k[kTetFaces[e[i].f][2]]};
        s.key = sorted3(s.v[0], s.v[1], s.v[2]);
        s.t0 = e[i].t;
        std::size_t j = i + 1;
        if (j < e.size() && e[j].key == e[i].key) s.t1 = e[j++].t;
        while (j < e.size() && e[j].key == e[i].key) ++j;  // a face in more than two tets (invalid input)
        out.push_back(s);
        i = j;
    }
}

bool MeshWork::is_interior(int32_t v) const {
    VertexCache& c = cache(v);
    if (opt.reuse_answers && c.interior_stamp == c.topo + 1) return c.interior;
    bool inner = true;
    const auto& l = c.star;
    for (int32_t t : l)
        if (mat[t] != mat[l[0]]) inner = false;
    if (inner) {
        // closed star: every face through v is shared by two tets of the star
        std::vector<StarFace> faces;
        star_faces(v, faces);
        for (const StarFace& s : faces)
            if (s.t1 < 0) inner = false;
    }
    c.interior_stamp = c.topo + 1;
    c.interior = inner;
    return inner;
}

const std::vector<int32_t>& MeshWork::star_neighbours(int32_t v) const {
    VertexCache& c = cache(v);
    if (opt.reuse_answers && c.neighbours_stamp == c.topo + 1) return c.neighbours;
    std::vector<int32_t>& nb = c.neighbours;
    nb.clear();
    for (int32_t t : c.star)
        for (int32_t x : tets[t])
            if (x != v) nb.push_back(x);
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    c.neighbours_stamp = c.topo + 1;
    return nb;
}

void MeshWork::interface_faces_from(const std::vector<StarFace>& faces, std::vector<IFace>& out) const {
    out.clear();
    for (const StarFace& s : faces) {
        if (!s.interface(mat)) continue;
        IFace f;
        if (s.t1 < 0) {
            f.v = s.v;
            f.label = make_label(mat[s.t0], kNoMaterial);
        } else {
            f.label = make_label(mat[s.t0], mat[s.t1]);
            f.v = mat[s.t0] < mat[s.t1] ? s.v : std::array<int32_t, 3>{s.v[0], s.v[2], s.v[1]};
        }
        out.push_back(f);
    }
}

void MeshWork::interface_faces(int32_t v, std::vector<IFace>& out) const {
    if (is_interior(v)) {
        out.clear();
        return;
    }
    VertexCache& c = cache(v);
    if (opt.reuse_answers && c.iface_stamp == c.topo + 1) {
        out = c.iface;
        return;
    }
    std::vector<StarFace> faces;
    star_faces(v, faces);
    interface_faces_from(faces, out);
    c.iface = out;
    c.iface_stamp = c.topo + 1;
}

void MeshWork::labels_of(int32_t v, std::vector<Label>& out) const {
    std::vector<IFace> faces;
    interface_faces(v, faces);
    out.clear();
    for (const IFace& f : faces) out.push_back(f.label);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
}

bool MeshWork::has_edge(int32_t a, int32_t b) const {
    if (star(b).size() < star(a).size()) std::swap(a, b);  // the smaller star (the answer is the same)
    for (int32_t t : star(a))
        if (tet_has(tets[t], b)) return true;
    return false;
}

bool MeshWork::has_face(int32_t a, int32_t b, int32_t c) const {
    for (int32_t t : star(a))
        if (tet_has(tets[t], b) && tet_has(tets[t], c)) return true;
    return false;
}

bool MeshWork::volume_ok(const std::vector<std::pair<MaterialId, double>>& delta) const {
    std::vector<double> d(material_drift.size(), 0.0);
    for (auto& [m, x] : delta)
        if (m >= 0 && m < static_cast<int>(d.size())) d[m] += x;
    for (std::size_t m = 0; m < d.size(); ++m)
        if (d[m] != 0 && std::abs(material_drift[m] + d[m]) > volume_tol * material_volume0[m]) return false;
    return true;
}

void MeshWork::apply_volume(const std::vector<std::pair<MaterialId, double>>& delta) {
    for (auto& [m, x] : delta)
        if (m >= 0 && m < static_cast<int>(material_drift.size())) material_drift[m] += x;
}

bool MeshWork::near_reference(const Vec3& p, Label label) const {
    return reference.within(p, label, tol * h);
}

bool MeshWork::new_face_ok(const std::array<Vec3, 3>& o, const std::array<Vec3, 3>& n, Label label,
                            bool check_normal) const {
    Vec3 no = cross(o[1] - o[0], o[2] - o[0]), nn = cross(n[1] - n[0], n[2] - n[0]);
    double lo = length(no), ln = length(nn);
    if (!(ln > (check_normal ? 1e-10 : 1e-16) * h * h)) return false;
    // an old sliver triangle far smaller than the new one has no meaningful normal
    if (check_normal && lo >= 0.05 * ln && dot(no, nn) < cos_normal * lo * ln) return false;
    const Vec3 samples[4] = {(n[0] + n[1] + n[2]) / 3.0, (n[0] + n[1]) * 0.5, (n[1] + n[2]) * 0.5, (n[2] + n[0]) * 0.5};
    for (const Vec3& p : samples)
        if (!near_reference(p, label)) return false;
    return true;
}

}  // namespace strata::improve
