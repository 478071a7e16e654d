#include "runtime/model_info.h"

#include "runtime/tet_quality.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace strata {
namespace {

std::string num(double x) {
    if (!std::isfinite(x)) return x > 0 ? "inf" : (x < 0 ? "-inf" : "nan");
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", x);
    return b;
}

// JSON is read by programs: the shortest text that reads back as the same double.
std::string json_num(double x) {
    if (!std::isfinite(x)) return "null";
    char b[64];
    const auto r = std::to_chars(b, b + sizeof b, x);
    return std::string(b, r.ptr);
}

std::string json_string(const std::string& s) {
    std::string o = "\"";
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') o += '\\', o += static_cast<char>(c);
        else if (c < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", c);
            o += b;
        } else o += static_cast<char>(c);
    }
    return o + "\"";
}

// Ten bins as bars of up to 30 '#', each line labelled by label(bin, buffer, size).
template <class Label>
void histogram(std::ostringstream& o, const std::array<std::size_t, 10>& counts, Label&& label) {
    std::size_t most = 1;
    for (auto c : counts) most = std::max(most, c);
    for (int b = 0; b < 10; ++b) {
        char text[32];
        label(b, text, sizeof text);
        const std::size_t c = counts[b], bar = static_cast<std::size_t>(std::lround(30.0 * c / most));
        o << text << std::string(bar, '#') << std::string(30 - bar, ' ') << ' ' << c << "\n";
    }
}

}  // namespace

ModelInfo model_info(const TetModel& m) {
    ModelInfo info;
    info.tets = m.tets.size();
    info.vertices = m.positions.size();
    info.boundary_triangles = m.boundary.size();
    info.bounds = m.bounds();
    info.materials.resize(m.materials.size());
    std::vector<int32_t> last(m.positions.size(), -1);  // last material counted at each vertex, per pass
    for (int mi = 0; mi < m.materials.size(); ++mi) info.materials[mi].name = m.materials[mi].name;
    for (int32_t t = 0; t < m.num_tets(); ++t) {
        MaterialId id = m.tet_material[t];
        if (id < 0 || id >= m.materials.size()) continue;
        info.materials[id].tets++;
        info.materials[id].volume += m.tet_volume(t);
    }
    for (int mi = 0; mi < m.materials.size(); ++mi)
        for (int32_t t = 0; t < m.num_tets(); ++t) {
            if (m.tet_material[t] != mi) continue;
            for (int32_t v : m.tets[t])
                if (last[v] != mi) last[v] = mi, info.materials[mi].vertices++;
        }
    info.check = check_model(m);
    info.quality = measure_quality(m);
    const std::vector<double> q = model_tet_qualities(m);
    if (!q.empty()) {
        double sum = 0, lo = INFINITY;
        for (double x : q) {
            sum += x, lo = std::min(lo, x);
            ++info.paper_quality.histogram[std::clamp(static_cast<int>(x), 0, 9)];
        }
        info.paper_quality.min = lo;
        info.paper_quality.mean = sum / static_cast<double>(q.size());
    }
    info.outside_angle_bounds = survey_bad_tets(m, kGoodMinDihedralDeg, kGoodMaxDihedralDeg).count;
    return info;
}

std::string model_info_text(const ModelInfo& info) {
    std::ostringstream o;
    o << "tets          " << info.tets << "\n";
    o << "vertices      " << info.vertices << "\n";
    o << "boundary      " << info.boundary_triangles << " triangles\n";
    if (!info.bounds.empty())
        o << "bounds        [" << num(info.bounds.lo.x) << ", " << num(info.bounds.lo.y) << ", " << num(info.bounds.lo.z)
          << "] .. [" << num(info.bounds.hi.x) << ", " << num(info.bounds.hi.y) << ", " << num(info.bounds.hi.z) << "]\n";
    o << "conformity    " << info.check.summary() << "\n";
    if (info.check.crack_faces) o << "cracks        " << info.check.crack_faces << " separated faces\n";
    if (info.tets) {
        const QualityStats& q = info.quality;
        o << "dihedral      min " << num(q.min_dihedral_deg) << " deg, max " << num(q.max_dihedral_deg) << " deg\n";
        o << "bad tets      " << info.outside_angle_bounds << " with a dihedral angle under " << num(kGoodMinDihedralDeg)
          << " or over " << num(kGoodMaxDihedralDeg) << " deg\n";
        o << "radius ratio  min " << num(q.min_radius_ratio) << ", mean " << num(q.mean_radius_ratio) << "\n";
        histogram(o, q.radius_ratio_histogram, [](int b, char* label, std::size_t n) {
            std::snprintf(label, n, "  %.1f-%.1f  ", b / 10.0, (b + 1) / 10.0);
        });
        const PaperQuality& pq = info.paper_quality;
        o << "quality       min " << num(pq.min) << ", mean " << num(pq.mean)
          << " (paper §4.4: 0.7 shape + 0.3 size, 0..10, size against volume / tets)\n";
        histogram(o, pq.histogram, [](int b, char* label, std::size_t n) { std::snprintf(label, n, "  %2d-%-2d    ", b, b + 1); });
    }
    o << "materials\n";
    std::size_t w = 8;
    for (const auto& mi : info.materials) w = std::max(w, mi.name.size());
    char line[256];
    std::snprintf(line, sizeof line, "  %-*s %10s %10s %12s\n", static_cast<int>(w), "name", "tets", "vertices", "volume");
    o << line;
    for (const auto& mi : info.materials) {
        std::snprintf(line, sizeof line, "  %-*s %10zu %10zu %12s\n", static_cast<int>(w), mi.name.c_str(), mi.tets,
                      mi.vertices, num(mi.volume).c_str());
        o << line;
    }
    return o.str();
}

std::string model_info_json(const ModelInfo& info) {
    std::ostringstream o;
    const ModelCheck& c = info.check;
    const QualityStats& q = info.quality;
    o << "{\n  \"tets\": " << info.tets << ",\n  \"vertices\": " << info.vertices
      << ",\n  \"boundary_triangles\": " << info.boundary_triangles << ",\n";
    if (info.bounds.empty()) o << "  \"bounds\": null,\n";
    else
        o << "  \"bounds\": {\"min\": [" << json_num(info.bounds.lo.x) << ", " << json_num(info.bounds.lo.y) << ", "
          << json_num(info.bounds.lo.z) << "], \"max\": [" << json_num(info.bounds.hi.x) << ", "
          << json_num(info.bounds.hi.y) << ", " << json_num(info.bounds.hi.z) << "]},\n";
    o << "  \"conforming\": " << (c.conforming() ? "true" : "false") << ",\n";
    o << "  \"check\": {\"nonpositive_tets\": " << c.nonpositive_tets << ", \"overshared_faces\": " << c.overshared_faces
      << ", \"misoriented_faces\": " << c.misoriented_faces << ", \"neighbor_errors\": " << c.neighbor_errors
      << ", \"boundary_faces\": " << c.boundary_faces << ", \"boundary_list_errors\": " << c.boundary_list_errors
      << ", \"nonmanifold_edges\": " << c.nonmanifold_edges << ", \"bad_vertex_refs\": " << c.bad_vertex_refs
      << ", \"crack_faces\": " << c.crack_faces << "},\n";
    if (info.tets) {
        o << "  \"dihedral_deg\": {\"min\": " << json_num(q.min_dihedral_deg) << ", \"max\": " << json_num(q.max_dihedral_deg)
          << "},\n";
        o << "  \"radius_ratio\": {\"min\": " << json_num(q.min_radius_ratio) << ", \"mean\": " << json_num(q.mean_radius_ratio)
          << ", \"histogram\": [";
        for (int b = 0; b < 10; ++b) o << (b ? ", " : "") << q.radius_ratio_histogram[b];
        o << "]},\n";
        o << "  \"outside_12_162_deg\": " << info.outside_angle_bounds << ",\n";
        o << "  \"quality\": {\"min\": " << json_num(info.paper_quality.min) << ", \"mean\": "
          << json_num(info.paper_quality.mean) << ", \"histogram\": [";
        for (int b = 0; b < 10; ++b) o << (b ? ", " : "") << info.paper_quality.histogram[b];
        o << "]},\n";
    } else {
        o << "  \"dihedral_deg\": null,\n  \"radius_ratio\": null,\n  \"outside_12_162_deg\": null,\n  \"quality\": null,\n";
    }
    o << "  \"materials\": [";
    for (std::size_t i = 0; i < info.materials.size(); ++i) {
        const auto& mi = info.materials[i];
        o << (i ? ",\n    " : "\n    ") << "{\"name\": " << json_string(mi.name) << ", \"tets\": " << mi.tets
          << ", \"vertices\": " << mi.vertices << ", \"volume\": " << json_num(mi.volume) << "}";
    }
    o << (info.materials.empty() ? "]\n}\n" : "\n  ]\n}\n");
    return o.str();
}

std::string model_info_text(const TetModel& m) { return model_info_text(model_info(m)); }
std::string model_info_json(const TetModel& m) { return model_info_json(model_info(m)); }

}  // namespace strata
