// The original interfaces as a lazily bucketed triangle grid (see
// interface_reference.h).
#include "runtime/interface_reference.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "runtime/point_triangle.h"

namespace strata::improve {

uint64_t InterfaceReference::cell_key(int64_t i, int64_t j, int64_t k) const {
    const int64_t off = int64_t(1) << 20;
    return (static_cast<uint64_t>(i + off) << 42) | (static_cast<uint64_t>(j + off) << 21) | static_cast<uint64_t>(k + off);
}

void InterfaceReference::cell_range(const Triangle& t, int32_t r[6]) const {
    Box tb;
    for (const Vec3& p : t.p) tb.extend(p);
    tb = tb.grown(reach_);
    const Vec3 lo = (tb.lo - origin_) / h_, hi = (tb.hi - origin_) / h_;
    for (int a = 0; a < 3; ++a) {
        r[a] = static_cast<int32_t>(std::floor(lo[a]));
        r[3 + a] = static_cast<int32_t>(std::floor(hi[a]));
    }
}

void InterfaceReference::build(const std::vector<Vec3>& pos, const std::vector<IFace>& faces, double h, double reach) {
    Box b;
    for (const Vec3& p : pos) b.extend(p);
    auto tris = std::make_shared<std::vector<Triangle>>(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i) {
        Triangle& t = (*tris)[i];
        t.p = {pos[faces[i].v[0]], pos[faces[i].v[1]], pos[faces[i].v[2]]};
        t.label = faces[i].label;
        t.rank = {0, 0, static_cast<int32_t>(i)};
    }
    std::vector<int64_t> ids(faces.size());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int64_t>(i);
    build(std::move(ids), [tris](int64_t id, Triangle& out) { out = (*tris)[id]; }, b.empty() ? Vec3{} : b.lo, h,
          reach);
}

void InterfaceReference::build(std::vector<int64_t> ids, Source source, const Vec3& origin, double h, double reach) {
    source_ = std::move(source);
    origin_ = origin;
    h_ = h;
    reach_ = reach;
    tris_.clear();
    balls_.clear();
    read_.clear();
    cells_.clear();
    last_key_ = ~uint64_t(0);
    last_cell_ = nullptr;
    bins_.resize(ids.size());
    std::vector<int> spans(ids.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ids.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        Triangle t;
        int32_t c[6];
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            source_(ids[i], t);
            cell_range(t, c);
            bins_[i] = {cell_key(c[0], c[1], c[2]), ids[i]};
            spans[i] = std::max({c[3] - c[0], c[4] - c[1], c[5] - c[2]});
        }
    });
    span_ = 0;
    for (int s : spans) span_ = std::max(span_, s);
    std::sort(bins_.begin(), bins_.end());
}

int32_t InterfaceReference::triangle(int64_t id) const {
    auto it = read_.find(id);
    if (it != read_.end()) return it->second;
    const int32_t i = static_cast<int32_t>(tris_.size());
    tris_.emplace_back();
    source_(id, tris_.back());
    const Triangle& t = tris_.back();
    const Vec3 c = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
    balls_.push_back({c, std::max({length(t.p[0] - c), length(t.p[1] - c), length(t.p[2] - c)})});
    read_.emplace(id, i);
    return i;
}

const std::vector<int32_t>& InterfaceReference::cell(int64_t i, int64_t j, int64_t k) const {
    const uint64_t key = cell_key(i, j, k);
    if (key == last_key_) return *last_cell_;
    auto found = cells_.find(key);
    if (found != cells_.end()) {
        last_key_ = key, last_cell_ = &found->second;  // (unordered_map nodes stay put)
        return found->second;
    }
    // every triangle whose grown box covers the cell has its low corner
    // within span_ cells below it on each axis
    std::vector<int32_t> list;
    for (int64_t z = k - span_; z <= k; ++z)
        for (int64_t y = j - span_; y <= j; ++y)
            for (int64_t x = i - span_; x <= i; ++x) {
                const uint64_t b = cell_key(x, y, z);
                auto it = std::lower_bound(bins_.begin(), bins_.end(), std::make_pair(b, INT64_MIN));
                for (; it != bins_.end() && it->first == b; ++it) {
                    const int32_t t = triangle(it->second);
                    int32_t r[6];
                    cell_range(tris_[t], r);
                    if (r[3] >= i && r[4] >= j && r[5] >= k) list.push_back(t);
                }
            }
    std::sort(list.begin(), list.end(), [&](int32_t a, int32_t b) { return tris_[a].rank < tris_[b].rank; });
    last_key_ = key;
    last_cell_ = &cells_.emplace(key, std::move(list)).first->second;
    return *last_cell_;
}

bool InterfaceReference::project(Vec3 p, Label label, Vec3& out) const {
    if (bins_.empty()) return false;
    const Vec3 c = (p - origin_) / h_;
    const auto& list = cell(static_cast<int64_t>(std::floor(c.x)), static_cast<int64_t>(std::floor(c.y)),
                            static_cast<int64_t>(std::floor(c.z)));
    // A triangle whose ball is farther than the best so far (or than
    // reach: then the answer is "none" anyway) cannot win; the slack covers
    // rounding, so the winner is the one the full scan would find.
    const double slack = 1e-9 * h_;
    double best = INFINITY;
    for (int32_t id : list) {
        const Triangle& t = tris_[id];
        if (t.label != label) continue;
        const double lower = length(p - balls_[id].c) - balls_[id].r;
        if (lower > std::min(best, reach_) + slack) continue;
        Vec3 q = closest_on_triangle(p, t.p[0], t.p[1], t.p[2]).point;
        double d = length(q - p);
        if (d < best) best = d, out = q;
    }
    return best <= reach_;
}

bool InterfaceReference::within(const Vec3& p, Label label, double d) const {
    if (bins_.empty()) return false;
    d = std::min(d, reach_);  // (distance() says infinity beyond reach)
    const Vec3 c = (p - origin_) / h_;
    const auto& list = cell(static_cast<int64_t>(std::floor(c.x)), static_cast<int64_t>(std::floor(c.y)),
                            static_cast<int64_t>(std::floor(c.z)));
    const double slack = 1e-9 * h_;
    for (int32_t id : list) {
        const Triangle& t = tris_[id];
        if (t.label != label) continue;
        if (length(p - balls_[id].c) - balls_[id].r > d + slack) continue;
        if (length(closest_on_triangle(p, t.p[0], t.p[1], t.p[2]).point - p) <= d) return true;
    }
    return false;
}

double InterfaceReference::distance(const Vec3& p, Label label) const {
    Vec3 q;
    if (!project(p, label, q)) return INFINITY;
    return length(q - p);
}

}  // namespace strata::improve
