// Software rasteriser: perspective camera, z-buffer, perspective-correct
// interpolation of normals and colours, Lambert + a little specular, box
// supersampling. The cut-away clips boundary triangles against the plane
// (Sutherland-Hodgman) and fills each cut tet's section polygon with its
// material colour.
#include "runtime/render_png.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "runtime/atomic_output.h"
#include "runtime/errors.h"
#include "runtime/png_encode.h"
#include "runtime/tet_index.h"

namespace strata {
namespace {

struct Vtx {
    Vec3 p, n, c;
};

struct Camera {
    Vec3 eye, right, up, fwd;
    double f = 1, cx = 0, cy = 0;
    // screen x, y and view depth
    Vec3 project(const Vec3& p) const {
        Vec3 q = p - eye;
        double z = dot(q, fwd);
        return {cx + f * dot(q, right) / z, cy - f * dot(q, up) / z, z};
    }
};

Vec3 to_vec(const Color3& c) { return {c[0], c[1], c[2]}; }
Vec3 to_vec(const std::array<float, 3>& c, int) { return {c[0], c[1], c[2]}; }

class Raster {
public:
    Raster(int w, int h, const Camera& cam, const RenderOptions& o) : w_(w), h_(h), cam_(cam), opt_(o) {
        color_.resize(static_cast<std::size_t>(w) * h);
        depth_.assign(static_cast<std::size_t>(w) * h, std::numeric_limits<float>::infinity());
        for (int y = 0; y < h; ++y) {
            double t = static_cast<double>(y) / std::max(1, h - 1);
            Vec3 top{0.94, 0.96, 0.99}, bottom{0.60, 0.66, 0.75};
            Vec3 c = top * (1 - t) + bottom * t;
            for (int x = 0; x < w; ++x) color_[static_cast<std::size_t>(y) * w + x] = c;
        }
        Vec3 l = normalize(o.light_dir);
        light_ = normalize(cam.right * l.x + cam.up * l.y - cam.fwd * l.z);
    }

    void triangle(const Vtx& a, const Vtx& b, const Vtx& c) {
        Vec3 s[3] = {cam_.project(a.p), cam_.project(b.p), cam_.project(c.p)};
        const Vtx* v[3] = {&a, &b, &c};
        const double near = 1e-6;
        if (s[0].z <= near || s[1].z <= near || s[2].z <= near) return;
        double area = (s[1].x - s[0].x) * (s[2].y - s[0].y) - (s[2].x - s[0].x) * (s[1].y - s[0].y);
        if (std::abs(area) < 1e-12) return;
        int x0 = std::max(0, static_cast<int>(std::floor(std::min({s[0].x, s[1].x, s[2].x}))));
        int x1 = std::min(w_ - 1, static_cast<int>(std::ceil(std::max({s[0].x, s[1].x, s[2].x}))));
        int y0 = std::max(0, static_cast<int>(std::floor(std::min({s[0].y, s[1].y, s[2].y}))));
        int y1 = std::min(h_ - 1, static_cast<int>(std::ceil(std::max({s[0].y, s[1].y, s[2].y}))));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                double px = x + 0.5, py = y + 0.5;
                double b0 = ((s[1].x - px) * (s[2].y - py) - (s[2].x - px) * (s[1].y - py)) / area;
                double b1 = ((s[2].x - px) * (s[0].y - py) - (s[0].x - px) * (s[2].y - py)) / area;
                double b2 = 1 - b0 - b1;
                if (b0 < 0 || b1 < 0 || b2 < 0) continue;
                // perspective-correct weights
                double w0 = b0 / s[0].z, w1 = b1 / s[1].z, w2 = b2 / s[2].z, ws = w0 + w1 + w2;
                double z = 1.0 / ws;
                std::size_t i = static_cast<std::size_t>(y) * w_ + x;
                if (z >= depth_[i]) continue;
                depth_[i] = static_cast<float>(z);
                w0 /= ws, w1 /= ws, w2 /= ws;
                Vec3 n = normalize(v[0]->n * w0 + v[1]->n * w1 + v[2]->n * w2);
                Vec3 col = v[0]->c * w0 + v[1]->c * w1 + v[2]->c * w2;
                Vec3 p = v[0]->p * w0 + v[1]->p * w1 + v[2]->p * w2;
                Vec3 view = normalize(cam_.eye - p);
                if (dot(n, view) < 0) n = -n;  // two-sided
                double diff = std::max(0.0, dot(n, light_));
                double fill = 0.25 * std::max(0.0, dot(n, -light_ * 0.5 + cam_.up * 0.5));
                Vec3 hv = normalize(light_ + view);
                double spec = 0.18 * std::pow(std::max(0.0, dot(n, hv)), 48);
                Vec3 out = col * (0.28 + 0.70 * diff + fill) + Vec3{spec, spec, spec};
                color_[i] = out;
            }
    }

    // A darkened line on already drawn surfaces (depth-tested with a bias).
    void line(const Vec3& a, const Vec3& b, double darken) {
        Vec3 s = cam_.project(a), e = cam_.project(b);
        if (s.z <= 1e-6 || e.z <= 1e-6) return;
        int steps = static_cast<int>(std::ceil(std::max(std::abs(e.x - s.x), std::abs(e.y - s.y)))) + 1;
        for (int k = 0; k <= steps; ++k) {
            double t = static_cast<double>(k) / steps;
            int x = static_cast<int>(s.x + (e.x - s.x) * t), y = static_cast<int>(s.y + (e.y - s.y) * t);
            if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
            double z = 1.0 / ((1 - t) / s.z + t / e.z);
            std::size_t i = static_cast<std::size_t>(y) * w_ + x;
            if (z <= depth_[i] * (1 + 2e-3)) color_[i] = color_[i] * darken;
        }
    }

    std::vector<uint8_t> downsample(int ss) const {
        int W = w_ / ss, H = h_ / ss;
        std::vector<uint8_t> rgb(static_cast<std::size_t>(W) * H * 3);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                Vec3 acc{0, 0, 0};
                for (int dy = 0; dy < ss; ++dy)
                    for (int dx = 0; dx < ss; ++dx) acc += color_[static_cast<std::size_t>(y * ss + dy) * w_ + x * ss + dx];
                acc = acc / (ss * ss);
                for (int k = 0; k < 3; ++k)
                    rgb[(static_cast<std::size_t>(y) * W + x) * 3 + k] =
                        static_cast<uint8_t>(std::lround(std::clamp(acc[k], 0.0, 1.0) * 255));
            }
        return rgb;
    }

private:
    int w_, h_;
    Camera cam_;
    const RenderOptions& opt_;
    std::vector<Vec3> color_;
    std::vector<float> depth_;
    Vec3 light_;
};

// Keeps the part of polygon `in` with side <= 0 (Sutherland-Hodgman).
std::vector<Vtx> clip(const std::vector<Vtx>& in, const Vec3& q, const Vec3& n) {
    std::vector<Vtx> out;
    for (std::size_t i = 0; i < in.size(); ++i) {
        const Vtx &a = in[i], &b = in[(i + 1) % in.size()];
        double da = dot(a.p - q, n), db = dot(b.p - q, n);
        if (da <= 0) out.push_back(a);
        if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
            double t = da / (da - db);
            out.push_back({a.p + (b.p - a.p) * t, a.n + (b.n - a.n) * t, a.c + (b.c - a.c) * t});
        }
    }
    return out;
}

Vec3 any_perpendicular(const Vec3& u) {
    Vec3 axis = std::abs(u.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    return normalize(axis - u * dot(axis, u));
}

}  // namespace

std::vector<uint8_t> render_rgb(const TetModel& m, const RenderOptions& o) {
    if (o.width < 1 || o.height < 1 || o.width > 16384 || o.height > 16384 || o.supersample < 1 || o.supersample > 8)
        throw RuntimeError(ErrorKind::BadInput, "image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                                                    " (supersample " + std::to_string(o.supersample) + ") is out of range");
    const int ss = o.supersample, W = o.width * ss, H = o.height * ss;
    Box bb = m.bounds();
    Vec3 centre = bb.empty() ? Vec3{0, 0, 0} : bb.center();
    double R = 0;  // bounding sphere about the box centre
    for (const Vec3& p : m.positions) R = std::max(R, length(p - centre));
    if (!(R > 0)) R = 1.0;
    Vec3 up = normalize(o.up);
    if (length(up) == 0) up = {0, 0, 1};
    Vec3 e1 = any_perpendicular(up), e2 = cross(up, e1);
    double az = o.azimuth_deg * M_PI / 180, el = o.elevation_deg * M_PI / 180;
    Vec3 d = (e1 * std::cos(az) + e2 * std::sin(az)) * std::cos(el) + up * std::sin(el);
    double half_fov = 0.5 * o.fov_deg * M_PI / 180;
    double aspect = static_cast<double>(o.width) / o.height;
    double fit = std::sin(std::atan(std::tan(half_fov) * std::min(1.0, aspect)));
    double dist = o.distance > 0 ? o.distance : 1.12 / fit;
    Camera cam;
    cam.eye = centre + d * (R * dist);
    cam.fwd = -d;
    cam.right = normalize(cross(cam.fwd, up));
    if (length(cam.right) == 0) cam.right = e1;
    cam.up = cross(cam.right, cam.fwd);
    cam.f = 0.5 * H / std::tan(half_fov);
    cam.cx = 0.5 * W;
    cam.cy = 0.5 * H;
    Raster r(W, H, cam, o);

    Vec3 cn = normalize(o.cut_normal), cq = o.cut_at_centre ? centre : o.cut_point;
    if (length(cn) == 0) cn = normalize(d * std::cos(55 * M_PI / 180) + cam.right * std::sin(55 * M_PI / 180));
    bool cut = o.cut_away;
    // A vertex on a material interface has one colour for both sides, which
    // would blur the interface over a row of triangles. Each corner instead
    // takes its tet's material colour plus the vertex colour's departure from
    // its default (the mean of the incident materials): crisp materials, and
    // colours painted onto vertices by operators still show.
    auto material_color = [&](int32_t t) {
        MaterialId mi = m.tet_material[t];
        return (mi >= 0 && mi < m.materials.size()) ? m.materials[mi].color : Vec3{0.8, 0.8, 0.8};
    };
    std::vector<Vec3> paint(m.positions.size(), Vec3{0, 0, 0});
    if (m.colors.size() == m.positions.size() && !m.boundary.empty()) {
        const TetModel::Topology& topo = m.topology();
        for (const BoundaryTriangle& b : m.boundary)
            for (int32_t v : b.v) {
                Vec3 mean{0, 0, 0};
                int n = 0;
                for (const int32_t* it = topo.begin(v); it != topo.end(v); ++it, ++n) mean += material_color(*it);
                if (n) paint[v] = to_vec(m.colors[v]) - mean / n;
            }
    }
    for (const BoundaryTriangle& b : m.boundary) {
        std::vector<Vtx> poly(3);
        Vec3 base = material_color(b.tet);
        for (int k = 0; k < 3; ++k) {
            int32_t v = b.v[k];
            Vec3 c = base + paint[v];
            c = {std::clamp(c.x, 0.0, 1.0), std::clamp(c.y, 0.0, 1.0), std::clamp(c.z, 0.0, 1.0)};
            poly[k] = {m.positions[v], to_vec(b.normal[k], 0), c};
        }
        if (cut) poly = clip(poly, cq, cn);
        for (std::size_t k = 1; k + 1 < poly.size(); ++k) r.triangle(poly[0], poly[k], poly[k + 1]);
    }
    if (cut) {
        std::vector<std::pair<Vec3, Vec3>> edges;
        for (int32_t t = 0; t < m.num_tets(); ++t) {
            const Tet& k = m.tets[t];
            double s[4];
            double lo = INFINITY, hi = -INFINITY;
            for (int i = 0; i < 4; ++i) {
                s[i] = dot(m.positions[k[i]] - cq, cn);
                lo = std::min(lo, s[i]), hi = std::max(hi, s[i]);
            }
            if (!(lo < 0 && hi > 0)) continue;
            std::vector<Vec3> pts;
            static const int E[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
            for (const auto& e : E) {
                double a = s[e[0]], b = s[e[1]];
                if ((a < 0) != (b < 0) && a != b) {
                    double t2 = a / (a - b);
                    pts.push_back(m.positions[k[e[0]]] + (m.positions[k[e[1]]] - m.positions[k[e[0]]]) * t2);
                }
            }
            if (pts.size() < 3) continue;
            Vec3 c{0, 0, 0};
            for (auto& p : pts) c += p;
            c = c / static_cast<double>(pts.size());
            Vec3 u = any_perpendicular(cn), w = cross(cn, u);
            std::sort(pts.begin(), pts.end(), [&](const Vec3& a, const Vec3& b) {
                return std::atan2(dot(a - c, w), dot(a - c, u)) < std::atan2(dot(b - c, w), dot(b - c, u));
            });
            MaterialId mi = m.tet_material[t];
            Vec3 col = (mi >= 0 && mi < m.materials.size()) ? m.materials[mi].color : Vec3{0.8, 0.8, 0.8};
            for (std::size_t i = 1; i + 1 < pts.size(); ++i)
                r.triangle({pts[0], cn, col}, {pts[i], cn, col}, {pts[i + 1], cn, col});
            if (o.cut_edges)
                for (std::size_t i = 0; i < pts.size(); ++i) edges.emplace_back(pts[i], pts[(i + 1) % pts.size()]);
        }
        for (auto& [a, b] : edges) r.line(a, b, 0.86);
    }
    return r.downsample(ss);
}

void render_png(const TetModel& m, const std::string& path, const RenderOptions& o) {
    std::vector<uint8_t> rgb = render_rgb(m, o);
    std::string png = encode_png(rgb, o.width, o.height);
    AtomicOutput out(path);
    out.write(png.data(), png.size());
    out.commit();
}

void render_overview_png(const TetModel& m, const std::string& path, const RenderOptions& base) {
    RenderOptions outside = base, inside = base;
    inside.cut_away = true;
    std::vector<uint8_t> left = render_rgb(m, outside), right = render_rgb(m, inside);
    const int w = base.width, h = base.height;
    std::vector<uint8_t> rgb(static_cast<std::size_t>(2 * w) * h * 3);
    for (int y = 0; y < h; ++y) {
        std::copy_n(&left[static_cast<std::size_t>(y) * w * 3], w * 3, &rgb[static_cast<std::size_t>(y) * 2 * w * 3]);
        std::copy_n(&right[static_cast<std::size_t>(y) * w * 3], w * 3,
                    &rgb[(static_cast<std::size_t>(y) * 2 * w + w) * 3]);
    }
    std::string png = encode_png(rgb, 2 * w, h);
    AtomicOutput out(path);
    out.write(png.data(), png.size());
    out.commit();
}

}  // namespace strata
