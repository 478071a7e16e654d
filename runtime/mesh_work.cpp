// MeshWork: the editable mesh behind improve_mesh (see mesh_work.h).
#include "runtime/mesh_work.h"

#include <algorithm>
#include <cmath>

#include "runtime/errors.h"
#include "runtime/point_triangle.h"
#include "runtime/tet_quality.h"

namespace strata::improve {

// --- reference interfaces ----------------------------------------------------

uint64_t InterfaceReference::cell_key(int64_t i, int64_t j, int64_t k) const {
    const int64_t off = int64_t(1) << 20;
    return (static_cast<uint64_t>(i + off) << 42) | (static_cast<uint64_t>(j + off) << 21) | static_cast<uint64_t>(k + off);
}

void InterfaceReference::build(const std::vector<Vec3>& pos, const std::vector<IFace>& faces, double h, double reach) {
    h_ = h;
    reach_ = reach;
    Box b;
    for (const Vec3& p : pos) b.extend(p);
    origin_ = b.empty() ? Vec3{} : b.lo;
    tris_.clear();
    labels_.clear();
    cells_.clear();
    for (const IFace& f : faces) {
        std::array<Vec3, 3> t{pos[f.v[0]], pos[f.v[1]], pos[f.v[2]]};
        const int32_t id = static_cast<int32_t>(tris_.size());
        tris_.push_back(t);
        labels_.push_back(f.label);
        Box tb;
        for (const Vec3& p : t) tb.extend(p);
        tb = tb.grown(reach);
        const Vec3 lo = (tb.lo - origin_) / h, hi = (tb.hi - origin_) / h;
        for (int64_t k = static_cast<int64_t>(std::floor(lo.z)); k <= static_cast<int64_t>(std::floor(hi.z)); ++k)
            for (int64_t j = static_cast<int64_t>(std::floor(lo.y)); j <= static_cast<int64_t>(std::floor(hi.y)); ++j)
                for (int64_t i = static_cast<int64_t>(std::floor(lo.x)); i <= static_cast<int64_t>(std::floor(hi.x)); ++i)
                    cells_.push_back({cell_key(i, j, k), id});
    }
    std::sort(cells_.begin(), cells_.end());
}

bool InterfaceReference::project(const Vec3& p, Label label, Vec3& out) const {
    const Vec3 c = (p - origin_) / h_;
    const uint64_t key = cell_key(static_cast<int64_t>(std::floor(c.x)), static_cast<int64_t>(std::floor(c.y)),
                                  static_cast<int64_t>(std::floor(c.z)));
    auto it = std::lower_bound(cells_.begin(), cells_.end(), std::make_pair(key, int32_t(-1)));
    double best = INFINITY;
    for (; it != cells_.end() && it->first == key; ++it) {
        if (labels_[it->second] != label) continue;
        const auto& t = tris_[it->second];
        Vec3 q = closest_on_triangle(p, t[0], t[1], t[2]).point;
        double d = length(q - p);
        if (d < best) best = d, out = q;
    }
    return best <= reach_;
}

double InterfaceReference::distance(const Vec3& p, Label label) const {
    Vec3 q;
    if (!project(p, label, q)) return INFINITY;
    return length(q - p);
}

// --- construction and output -------------------------------------------------

MeshWork::MeshWork(const TetModel& m, const ImproveOptions& o) : opt(o) {
    pos = m.positions;
    tets = m.tets;
    mat = m.tet_material;
    has_params = !m.tet_params.empty();
    if (has_params) params = m.tet_params;
    const int32_t nt = m.num_tets();
    alive.assign(nt, 1);
    vt.assign(pos.size(), {});
    std::vector<double> vols(nt);
    for (int32_t t = 0; t < nt; ++t) {
        vols[t] = volume(tets[t]);
        if (!(vols[t] > 0))
            throw RuntimeError(ErrorKind::BadInput, "mesh improvement needs positively oriented tets; tet " +
                                                        std::to_string(t) + " has volume " + std::to_string(vols[t]));
        for (int32_t v : tets[t]) vt[v].push_back(t);
    }
    live_tets = nt;
    double total = 0;
    material_volume0.assign(m.materials.size(), 0.0);
    for (int32_t t = 0; t < nt; ++t) {
        total += vols[t];
        if (mat[t] >= 0 && mat[t] < static_cast<int>(material_volume0.size())) material_volume0[mat[t]] += vols[t];
    }
    material_drift.assign(material_volume0.size(), 0.0);
    if (opt.length_scale > 0) {
        h = opt.length_scale;
    } else if (nt > 0) {
        std::vector<double> sorted = vols;
        std::nth_element(sorted.begin(), sorted.begin() + nt / 2, sorted.end());
        h = std::cbrt(6.0 * sorted[nt / 2]);
    }
    ideal_volume = nt > 0 ? total / static_cast<double>(opt.target_tets > 0 ? opt.target_tets : nt) : 1.0;
    // above rounding noise of the determinant at this scale; tiny tets are
    // legal (the quality criterion judges them), inverted ones are not
    vol_eps = 1e-14 * h * h * h;
    tol = std::min(opt.interface_tolerance, opt.max_interface_tolerance);
    volume_tol = std::min(opt.volume_tolerance, opt.max_volume_tolerance);
    cos_normal = std::cos(opt.max_normal_change_deg * M_PI / 180.0);
    quality.resize(nt);
    for (int32_t t = 0; t < nt; ++t) quality[t] = score(tets[t]);
    vstamp.assign(pos.size(), 0);
    tried.assign(nt, 0);
    interior_stamp.assign(pos.size(), 0);
    interior_cache.assign(pos.size(), 0);
    iface_stamp.assign(pos.size(), 0);
    iface_cache.assign(pos.size(), {});

    // The original interfaces, each triangle once (gathered at its smallest vertex).
    std::vector<IFace> all, here;
    for (int32_t v = 0; v < static_cast<int32_t>(pos.size()); ++v) {
        interface_faces(v, here);
        for (const IFace& f : here)
            if (std::min({f.v[0], f.v[1], f.v[2]}) == v) all.push_back(f);
    }
    reference.build(pos, all, h, std::max(opt.max_interface_tolerance, opt.interface_tolerance) * h * 1.01);
}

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
            if (colors) out.colors[remap[v]] = original.colors[v];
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

// --- editing -------------------------------------------------------------------

double MeshWork::score(const Tet& t) const {
    return tet_quality(pos[t[0]], pos[t[1]], pos[t[2]], pos[t[3]], ideal_volume, opt.alpha);
}

int32_t MeshWork::add_tet(const Tet& t, MaterialId m, const TetParams* p) {
    const int32_t id = static_cast<int32_t>(tets.size());
    tets.push_back(t);
    mat.push_back(m);
    alive.push_back(1);
    quality.push_back(score(t));
    tried.push_back(0);
    if (has_params) params.push_back(p ? *p : TetParams{});
    for (int32_t v : t) vt[v].push_back(id);
    ++live_tets;
    return id;
}

void MeshWork::kill_tet(int32_t t) {
    alive[t] = 0;
    for (int32_t v : tets[t]) {
        auto& l = vt[v];
        l.erase(std::find(l.begin(), l.end(), t));
    }
    --live_tets;
}

void MeshWork::touch_tet(const Tet& t) {
    for (int32_t v : t) vstamp[v] = clock;
}

void MeshWork::touch_star(int32_t v) {
    vstamp[v] = clock;
    for (int32_t t : vt[v]) touch_tet(tets[t]);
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
    for (int32_t t : vt[v]) {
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
    if (interior_stamp[v] == vstamp[v] + 1) return interior_cache[v];
    bool inner = true;
    const auto& l = vt[v];
    for (int32_t t : l)
        if (mat[t] != mat[l[0]]) inner = false;
    if (inner) {
        // closed star: every face through v is shared by two tets of the star
        std::vector<StarFace> faces;
        star_faces(v, faces);
        for (const StarFace& s : faces)
            if (s.t1 < 0) inner = false;
    }
    interior_stamp[v] = vstamp[v] + 1;
    interior_cache[v] = inner;
    return inner;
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
    if (iface_stamp[v] == vstamp[v] + 1) {
        out = iface_cache[v];
        return;
    }
    std::vector<StarFace> faces;
    star_faces(v, faces);
    interface_faces_from(faces, out);
    iface_cache[v] = out;
    iface_stamp[v] = vstamp[v] + 1;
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
    for (int32_t t : vt[a])
        if (tet_has(tets[t], b)) return true;
    return false;
}

bool MeshWork::has_face(int32_t a, int32_t b, int32_t c) const {
    for (int32_t t : vt[a])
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
    return reference.distance(p, label) <= tol * h;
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
