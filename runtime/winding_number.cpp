#include "runtime/winding_number.h"

#include <algorithm>
#include <numeric>

namespace strata {

namespace {
constexpr double kFourPi = 4.0 * 3.14159265358979323846;
constexpr int kLeafSize = 8;
}  // namespace

double solid_angle(const Vec3& q, const Vec3& a0, const Vec3& b0, const Vec3& c0) {
    // Van Oosterom & Strackee (1983): tan(omega/2) = det / (...)
    const Vec3 a = a0 - q, b = b0 - q, c = c0 - q;
    const double la = length(a), lb = length(b), lc = length(c);
    const double det = dot(a, cross(b, c));
    const double den = la * lb * lc + dot(a, b) * lc + dot(b, c) * la + dot(c, a) * lb;
    return 2.0 * std::atan2(det, den);
}

WindingNumber::WindingNumber(const TriangleMesh& mesh, double beta) : beta_(beta) {
    tris_.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles)
        tris_.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
    order_.resize(tris_.size());
    std::iota(order_.begin(), order_.end(), 0);
    std::vector<Vec3> centroids(tris_.size());
    for (std::size_t i = 0; i < tris_.size(); ++i) centroids[i] = (tris_[i][0] + tris_[i][1] + tris_[i][2]) / 3.0;
    nodes_.reserve(2 * tris_.size() / kLeafSize + 2);
    if (!tris_.empty()) build(0, static_cast<int>(tris_.size()), centroids);
}

int WindingNumber::build(int first, int count, std::vector<Vec3>& centroids) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    Box box, cbox;
    Vec3 weighted{0, 0, 0}, area_normal{0, 0, 0};
    double area = 0;
    for (int i = first; i < first + count; ++i) {
        const auto& t = tris_[order_[i]];
        for (const auto& v : t) box.extend(v);
        cbox.extend(centroids[order_[i]]);
        Vec3 n = cross(t[1] - t[0], t[2] - t[0]) * 0.5;
        double a = length(n);
        area += a;
        area_normal += n;
        weighted += centroids[order_[i]] * a;
    }
    Node node;
    node.center = area > 0 ? weighted / area : box.center();
    node.area_normal = area_normal;
    for (int corner = 0; corner < 8; ++corner) {
        Vec3 p{corner & 1 ? box.hi.x : box.lo.x, corner & 2 ? box.hi.y : box.lo.y, corner & 4 ? box.hi.z : box.lo.z};
        node.radius = std::max(node.radius, length(p - node.center));
    }
    node.first = first;
    node.count = count;
    if (count > kLeafSize) {
        // Median split of the centroids along the longest axis.
        Vec3 s = cbox.size();
        int axis = (s.x >= s.y && s.x >= s.z) ? 0 : (s.y >= s.z ? 1 : 2);
        int half = count / 2;
        std::nth_element(order_.begin() + first, order_.begin() + first + half, order_.begin() + first + count,
                         [&](int a, int b) {
                             double ca = centroids[a][axis], cb = centroids[b][axis];
                             return ca != cb ? ca < cb : a < b;
                         });
        node.left = build(first, half, centroids);
        node.right = build(first + half, count - half, centroids);
    }
    nodes_[id] = node;
    return id;
}

double WindingNumber::operator()(const Vec3& q) const {
    if (nodes_.empty()) return 0.0;
    double sum = 0;
    int stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& n = nodes_[stack[--top]];
        const Vec3 r = n.center - q;
        const double d2 = dot(r, r);
        if (d2 > beta_ * beta_ * n.radius * n.radius) {
            // Dipole: the node's triangles seen as one oriented area element.
            sum += dot(r, n.area_normal) / (d2 * std::sqrt(d2));
        } else if (n.left < 0) {
            for (int i = n.first; i < n.first + n.count; ++i) {
                const auto& t = tris_[order_[i]];
                sum += solid_angle(q, t[0], t[1], t[2]);
            }
        } else {
            stack[top++] = n.right;
            stack[top++] = n.left;
        }
    }
    return sum / kFourPi;
}

double WindingNumber::exact(const Vec3& q) const {
    double sum = 0;
    for (const auto& t : tris_) sum += solid_angle(q, t[0], t[1], t[2]);
    return sum / kFourPi;
}

}  // namespace strata
