// The binding layer: lang::Program (typed description, no geometry) ->
// strata::Scene (runtime objects) -> sampled lattice -> TetModel -> files.
//
// Every runtime object is built from a description node that remembers where
// it was written, so a runtime failure (a missing mesh, a lattice too large
// for --max-memory) is reported at the script line that asked for it.
#include "lang/cli/realize.h"

#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "lang/builtins.h"
#include "lang/cli/bind_fields.h"
#include "lang/cli/bind_native.h"
#include "lang/cli/bind_support.h"
#include "runtime/errors.h"
#include "runtime/lattice_for_count.h"
#include "runtime/lattice_mesher.h"
#include "runtime/mesh_improve.h"
#include "runtime/model_check.h"
#include "runtime/model_io.h"
#include "runtime/odt_smoothing.h"
#include "runtime/progress.h"
#include "runtime/render_png.h"
#include "runtime/sampled_scene.h"
#include "runtime/tet_quality.h"
#include "runtime/tetgen_mesher.h"
#include "runtime/velocity_field.h"
#include "runtime/volume_surface_field.h"

namespace strata::cli {
namespace {

using lang::DValue;
using lang::Node;
using lang::NodePtr;
using lang::SourceRange;

// Everything one `strata run` builds, cached by description node so a volume
// named twice (in a precedence and in -o) is meshed once.
class Realizer {
public:
    Realizer(const lang::Program& program, const RunOptions& options, lang::DiagnosticEngine& diags)
        : program_(program),
          options_(options),
          diags_(diags),
          binder_(materials_),
          native_(program, options, diags, [this](const NodePtr& m) { return binder_.material(*m); }) {
        binder_.set_native(&native_);
    }

    // The model a value denotes (a volume, a precedence, or a loaded model).
    const TetModel& model(const DValue& value, const std::string& name);
    // The flattened precedence list of layered volumes a volume value denotes.
    std::vector<LayeredVolume> volumes(const DValue& value);

    FieldBinder& fields() { return binder_; }
    const lang::Program& program() const { return program_; }

private:
    std::vector<LayeredVolume> volume_node(const Node& node);
    LayerSpec layer(const DValue& value, bool* interior);
    std::string named_mesher(const Node& node) const;
    std::string mesher_of(const Node& node) const;
    std::size_t target_of(const Node& node) const;
    void finish_mesh(TetModel& model, const Node& node, const std::string& name, double h, double min_accuracy);
    void repair_and_smooth(TetModel& model, const Node& node, const std::string& name, double h, double min_accuracy);
    // scan: of this model, if it was scanned (shapes measured once)
    void smooth_free_vertices(TetModel& model, const std::string& name, TetShapeScan&& scan = {});
    void warn_thin_layers(const Scene& scene, double h, bool adaptive);
    void warn_hidden_features(const LatticeStats& stats, const MaterialTable& materials, double h, bool adaptive);

    const lang::Program& program_;
    const RunOptions& options_;
    lang::DiagnosticEngine& diags_;
    MaterialTable materials_;
    FieldBinder binder_;
    NativeBinder native_;
    std::vector<lang::SourceRange> layer_ranges_;  // by LayerSpec::origin
    std::vector<char> layer_warned_;
    std::set<int> features_warned_;  // layers (origins) warned of lost procedural features
    std::map<const Node*, std::vector<LayeredVolume>> volume_cache_;
    std::map<const Node*, TetModel> model_cache_;
};

LayerSpec Realizer::layer(const DValue& value, bool* interior) {
    const Node& node = require_node(value, "layer");
    *interior = node.builtin == "interior_layer";
    LayerSpec spec;
    spec.substance = binder_.substance(*node.arg("material"), node);
    const DValue* thickness = node.arg("thickness");
    if (thickness && std::holds_alternative<std::monostate>(thickness->data)) {
        spec.fill = true;  // the evaluator allows fill on interior layers only
    } else if (thickness) {
        spec.thickness = thickness->as_number();
    }
    if (const DValue* a = node.arg("accuracy")) spec.accuracy = a->as_number();
    spec.origin = static_cast<int>(layer_ranges_.size());
    layer_ranges_.push_back(node.range);
    layer_warned_.push_back(0);
    return spec;
}

// The advice that ends the resolution hints, unless the volume already
// uses the adaptive mesher.
const char* adaptive_hint(bool adaptive) {
    return adaptive ? "" : ", with `mesher = adaptive` to keep the tet count down";
}

// A layer far thinner than the lattice spacing cannot get well-shaped tets
// (a film of 0.16 h repairs to 12..162 degrees, one of 0.06 h leaves most
// of its tets bad): say so at the layer, with the resolution that would do,
// before the user meets the slivers. Thicknesses under a velocity are
// times, not distances, and are left alone.
void Realizer::warn_thin_layers(const Scene& scene, double h, bool adaptive) {
    constexpr double kThin = 0.1, kEnough = 0.16;  // in h
    for (const LayeredVolume& v : scene.precedence) {
        if (!v.field || is_velocity_field(*v.field)) continue;
        for (const auto* stack : {&v.interior, &v.exterior})
            for (const LayerSpec& l : *stack) {
                if (l.fill || l.origin < 0 || layer_warned_[l.origin] || !(l.thickness > 0) || !(l.thickness < kThin * h))
                    continue;
                layer_warned_[l.origin] = 1;
                char msg[400];
                std::snprintf(msg, sizeof msg,
                              "this layer is %.3g thick, %.2g of the lattice spacing h = %.3g: its tets cannot be well "
                              "shaped; a resolution about %.0f times finer (h <= %.3g) would do%s",
                              l.thickness, l.thickness / h, h, std::ceil(kEnough * h / l.thickness), l.thickness / kEnough,
                              adaptive_hint(adaptive));
                diags_.warning(layer_ranges_[l.origin], msg);
            }
    }
}

// A procedural layer whose function has features thinner than the lattice
// edges loses them wherever they fall between two vertices of one material
// (runtime/procedural_features.h): silent data loss, so say so at the layer
// when the feature lost most often is lost on more than a few of its edges
// (a curved boundary grazing an edge here and there is no such feature),
// with what would resolve it: an edge spanning a feature is longer than the
// feature's chord along it, so a lattice finer than the ratio of a hidden
// edge's length to its chord shows the feature on it (ProceduralFeatureStats::
// finer: that ratio on most of the hidden edges).
void Realizer::warn_hidden_features(const LatticeStats& stats, const MaterialTable& materials, double h,
                                    bool adaptive) {
    constexpr double kFraction = 0.005;  // of the layer's edges; see docs/language.md
    auto name = [&](MaterialId m) {
        return m >= 0 && m < materials.size() ? materials[m].name : std::string("nothing");
    };
    for (const ProceduralFeatureStats& f : stats.procedural_features) {
        if (options_.verbosity > 1)
            report_note("strata: material function " + f.function + ": " + std::to_string(f.edges_hidden) + " of " +
                        std::to_string(f.edges) + " edges hide a feature (" + std::to_string(f.edges_checked) +
                        " checked, " + std::to_string(f.pair_edges) + " the commonest), narrowest chord " +
                        std::to_string(f.narrowest) + ", " + std::to_string(f.seconds) + " s");
        if (f.origin < 0 || f.origin >= static_cast<int>(layer_ranges_.size()) || f.edges == 0 || !(f.width > 0) ||
            !(static_cast<double>(f.pair_edges) > kFraction * static_cast<double>(f.edges)) ||
            !features_warned_.insert(f.origin).second)
            continue;
        const double pct = 100.0 * static_cast<double>(f.pair_edges) / static_cast<double>(f.edges);
        const double finer = std::max(f.finer, 1.0);
        char msg[700];
        std::snprintf(msg, sizeof msg,
                      "the material function %s gives %s in features about %.2g wide, %s h = %.3g (e.g. at (%.3g, "
                      "%.3g, %.3g)): on %.*f %% of the lattice edges in this layer it lies between two samples of %s "
                      "and is lost there; a resolution about %.0f times finer (h <= %.3g) would resolve it%s",
                      f.function.c_str(), name(f.hidden).c_str(), f.width,
                      f.width < h ? "thinner than the lattice spacing" : "narrower than the lattice edges at spacing",
                      h, f.where.x, f.where.y, f.where.z, pct < 10 ? 1 : 0, pct, name(f.outer).c_str(),
                      // (chords are bisected to 2^-20 of an edge: a ratio a hair over an integer is that integer)
                      std::ceil(finer - 1e-3), h / finer, adaptive_hint(adaptive));
        diags_.warning(layer_ranges_[f.origin], msg);
    }
}

std::vector<LayeredVolume> Realizer::volume_node(const Node& node) {
    if (node.builtin == "precedence") {
        std::vector<LayeredVolume> out;
        for (int i = 1;; ++i) {
            const DValue* v = node.arg("volume_" + std::to_string(i));
            if (!v) break;
            auto part = volumes(*v);
            out.insert(out.end(), part.begin(), part.end());
        }
        return out;
    }
    if (node.builtin == "load")
        throw BindError(node.range, "a loaded model cannot be combined with other volumes yet", 70,
                        "use the loaded model directly, e.g. -o NAME=file or as a tool's model");
    if (node.builtin != "volume")
        throw BindError(node.range, "'" + node.builtin + "' is not a volume", 70);

    std::vector<LayeredVolume> out;
    LayeredVolume volume;
    volume.name = node.assigned_name.empty() ? "volume" : node.assigned_name;
    const DValue& df = *node.arg("distance_field");
    const Node* df_node = as_node(df);
    if (df_node && df_node->builtin == "from_volume_surface") {
        // Figure 2c: the inner volume keeps its materials; this volume's
        // layers wrap its outermost surface and apply where it gives none.
        out = volumes(*df_node->arg("volume"));
        Scene inner;
        inner.precedence = out;
        FieldPtr surface = guarded(df_node->range, [&] { return make_volume_surface_field(inner); });
        volume.field = binder_.with_velocity(surface, *df_node, df_node->range);
        volume.wraps_inner = true;
        volume.wrapped = static_cast<int>(out.size());
    } else {
        volume.field = binder_.field(df, node);
    }
    const DValue* accuracy = node.arg("accuracy");
    for (const DValue& item : std::get<lang::DList>(node.arg("layers")->data)) {
        bool interior = false;
        LayerSpec spec = layer(item, &interior);
        if (accuracy && spec.accuracy < 0) spec.accuracy = accuracy->as_number();
        (interior ? volume.interior : volume.exterior).push_back(std::move(spec));
    }
    if (const DValue* r = node.arg("resolution")) volume.resolution = static_cast<int>(r->as_number());
    if (!volume.resolution) volume.resolution = binder_.resolution_hint(df);
    out.push_back(std::move(volume));
    return out;
}

std::vector<LayeredVolume> Realizer::volumes(const DValue& value) {
    const Node& node = require_node(value, "volume");
    auto it = volume_cache_.find(&node);
    if (it != volume_cache_.end()) return it->second;
    auto result = volume_node(node);
    volume_cache_.emplace(&node, result);
    return result;
}

// The mesher of a volume: its own, or (precedence) the first of its volumes
// that names one, else --mesher, else lattice.
std::string Realizer::named_mesher(const Node& node) const {
    if (const DValue* m = node.arg("mesher")) return std::get<std::string>(m->data);
    if (node.builtin == "precedence")
        for (int i = 1;; ++i) {
            const DValue* v = node.arg("volume_" + std::to_string(i));
            if (!v) break;
            if (const Node* n = as_node(*v)) {
                std::string m = named_mesher(*n);
                if (!m.empty()) return m;
            }
        }
    return "";
}

std::string Realizer::mesher_of(const Node& node) const {
    std::string m = named_mesher(node);
    if (!m.empty()) return m;
    return options_.mesher.empty() ? "lattice" : options_.mesher;
}

// Where repair could not reach the angle bounds, say how many tets miss
// them, where the worst is and between which materials, and why such tets
// stay: a simulation user needs to know before the solver does.
void report_bad_tets(const TetModel& model, const std::string& name, double h, bool adaptive) {
    const BadTetSurvey s = survey_bad_tets(model, kGoodMinDihedralDeg, kGoodMaxDihedralDeg);
    if (s.worst < 0) return;
    std::string where;
    for (std::size_t i = 0; i < s.materials_at_worst.size(); ++i) {
        if (i > 0) where += i + 1 == s.materials_at_worst.size() ? " and " : ", ";
        where += model.materials[s.materials_at_worst[i]].name;
    }
    if (s.materials_at_worst.size() > 1) where = " where " + where + " meet";
    else if (!where.empty()) where = " in " + where;
    if (s.on_boundary) where += where.empty() ? " on the model's surface" : ", on the model's surface";
    char line[512];
    std::snprintf(line, sizeof line,
                  "strata: %s: %zu %s outside %g..%g degrees after repair; the worst (%.4g to %.4g "
                  "degrees) is at (%.3g, %.3g, %.3g)%s. Such tets sit where a layer is thinner than the lattice "
                  "spacing (h = %.3g) or two cuts graze each other; a finer `resolution` confines them%s.",
                  name.c_str(), s.count, s.count == 1 ? "tet stays" : "tets stay", kGoodMinDihedralDeg,
                  kGoodMaxDihedralDeg, s.worst_min_deg, s.worst_max_deg,
                  s.worst_centroid.x, s.worst_centroid.y,
                  s.worst_centroid.z, where.c_str(), h,
                  adaptive ? "" : " (with `mesher = adaptive` to keep the tet count down)");
    report_note(line);
}

// Every model but one kept as cut (--no-repair) ends with its vertices on
// no interface smoothed (runtime/odt_smoothing.h): rounder tets next to the
// cuts, the interfaces and volumes exactly as they are.
void Realizer::smooth_free_vertices(TetModel& model, const std::string& name, TetShapeScan&& scan) {
    OdtSmoothingOptions o;
    o.below_deg = kGoodMinDihedralDeg, o.above_deg = kGoodMaxDihedralDeg;
    o.measure_radius_ratio = options_.verbosity > 1;  // only -v reports it
    const OdtSmoothingStats st = smooth_interior_vertices(model, o, std::move(scan));
    if (options_.verbosity > 1) {
        char note[200];
        std::snprintf(note, sizeof note,
                      ": smoothing: %zu moves of the %zu vertices on no interface, mean radius ratio %.3f -> %.3f, %.2f s",
                      st.moves, st.candidates, st.mean_radius_ratio_before, st.mean_radius_ratio_after, st.seconds);
        report_note("strata: " + name + note);
    }
}

// From this many lattice tets (halved or more by tets = N) simplification
// takes long enough to point at the faster ways (finish_mesh).
constexpr std::size_t kHintTets = 50000;

// The tet count asked for: the volume's tets, else --tets (0: none).
std::size_t Realizer::target_of(const Node& node) const {
    if (const DValue* t = node.arg("tets")) return static_cast<std::size_t>(t->as_number());
    return options_.tets;
}

// Paper §4.4 after the lattice: TetGen on its interfaces, improvement and
// simplification toward a tet count, or neither; then (unless --no-repair,
// and not after TetGen) repair of the bad tets left and the smoothing of the
// vertices on no interface (after TetGen, the smoothing alone). A
// volume's own tets/mesher win over the command line's. h: the lattice
// spacing (the tolerances are in h; estimating it from cut-heavy models
// comes out too small). min_accuracy: LatticeStats::min_accuracy (where
// every interface is coarsened, repair may move them further if bad tets
// remain: repair_with_tolerance_ladder).
void Realizer::finish_mesh(TetModel& model, const Node& node, const std::string& name, double h, double min_accuracy) {
    const std::size_t target = target_of(node);
    const std::string mesher = mesher_of(node);
    if (mesher == "tetgen") {
        TetgenOptions o;
        o.target_tets = target;
        o.length_scale = h;
        o.progress = options_.verbosity > 0;
        model = guarded(node.range, [&] { return mesh_tetgen(model, o); });
        if (options_.repair) smooth_free_vertices(model, name);
    } else if (target > 0 || options_.improve) {
        // A long simplification of the uniform lattice: say what is faster
        // (docs/mesh-quality.md, "Getting N tets": the adaptive lattice with
        // its accuracy chosen for N got there 2.4-17x faster, its interfaces
        // moved less). Not for small models, which the loop does in seconds.
        if (mesher == "lattice" && target > 0 && options_.verbosity > 0 && model.tets.size() >= kHintTets &&
            model.tets.size() >= 2 * target)
            report_note("strata: " + name + ": simplifying " + std::to_string(model.tets.size()) + " tets to " +
                        std::to_string(target) +
                        " (the paper's loop, 3-20 thousand tets a second); mesher = adaptive starts its lattice near "
                        "the target instead, much faster, and a lower resolution makes fewer tets to begin with");
        ImproveOptions o;
        o.target_tets = target;
        o.progress = options_.verbosity > 0;
        o.length_scale = h;
        ImproveStats stats = guarded(node.range, [&] { return improve_mesh(model, o); });
        if (options_.verbosity > 1) {
            char note[320];
            std::snprintf(note, sizeof note,
                          ": %s: %zu -> %zu tets%s, minimum quality %.3g -> %.3g (%zu flips, %zu collapses, %zu moves; "
                          "%d passes, interfaces allowed to move %g h), %.2f s",
                          target > 0 ? "simplification" : "improvement", stats.tets_before, stats.tets_after,
                          target > 0 ? (" (target " + std::to_string(target) + ")").c_str() : "",
                          stats.min_quality_before, stats.min_quality_after,
                          stats.flips_23 + stats.flips_32 + stats.flips_22 + stats.flips_44 + stats.edge_removals,
                          stats.collapses, stats.smooths, stats.passes, stats.final_interface_tolerance, stats.seconds);
            report_note("strata: " + name + note);
        }
        if (target > 0 && !stats.target_met)
            strata::warn(name + ": simplification stopped at " + std::to_string(stats.tets_after) + " tets (target " +
                         std::to_string(target) + ") without degrading interfaces further");
        // the loop raises the paper's quality, not the angles: what it left
        // outside 12..162 degrees is repaired as a lattice's would be (the
        // lumpy candy, adaptive, simplified from its accuracy-chosen lattice
        // to 60 000 tets: 11 such tets, down to 6.6 degrees)
        if (options_.repair) repair_and_smooth(model, node, name, h, min_accuracy);
    } else if (options_.repair) {
        repair_and_smooth(model, node, name, h, min_accuracy);
    }
}

// Repair what warping (or the simplification) left: tets under 12 or over
// 162 degrees, near junctions and procedural boundaries; only the bad tets
// are worked on. Then the smoothing of the vertices on no interface.
void Realizer::repair_and_smooth(TetModel& model, const Node& node, const std::string& name, double h, double min_accuracy) {
    const std::string mesher = mesher_of(node);
    // The result is checked; a repair that broke conformity is dropped with
    // a warning instead of being written.
    ImproveOptions o = default_repair_options(h);
    o.progress = options_.verbosity > 0;
    // Nothing bad (the warped lattice often leaves nothing): no copy,
    // no repair, no check; the model is what repair would leave, and the
    // smoothing starts from the scan's shapes. (only whether any tet is
    // bad is read: the scan stops at the first)
    TetShapeScan scan = scan_tet_shapes(model, o.repair_below_dihedral_deg, o.repair_above_dihedral_deg);
    const bool bad = scan.bad() > 0;
    ImproveStats stats;
    bool conforming = true;
    TetModel repaired;
    if (bad) {
        // into `repaired`: the rungs start from `model`, kept to fall back on
        stats = guarded(node.range, [&] {
            return repair_with_tolerance_ladder(model, repaired, o, coarsened_repair_tolerance(min_accuracy, h));
        });
        conforming = check_model(repaired).conforming();
    }
    if (!conforming) {
        strata::warn(name + ": sliver repair made a non-conforming model; writing the model without repair");
    } else {
        if (bad) model = std::move(repaired);
        if (options_.verbosity > 1)
            report_note("strata: " + name + ": repair: " + std::to_string(stats.bad_before) +
                        " tets outside 12..162 degrees -> " + std::to_string(stats.bad_after) + " (" +
                        std::to_string(stats.flips_23 + stats.flips_32 + stats.flips_22 + stats.flips_44 +
                                       stats.edge_removals) +
                        " flips, " + std::to_string(stats.collapses) + " collapses, " +
                        std::to_string(stats.smooths) + " moves, " + std::to_string(stats.relabels) +
                        " relabelled" +
                        (stats.edge_splits > 0 ? ", " + std::to_string(stats.edge_splits) + " edges split" : std::string()) +
                        (stats.final_interface_tolerance > o.interface_tolerance
                             ? ", interfaces allowed to move " + lang::number_text(stats.final_interface_tolerance) +
                                   " h, all coarsened by accuracy"
                             : std::string()) +
                        (stats.second_pass_tolerance > 0
                             ? ", then a second pass at " + lang::number_text(stats.second_pass_tolerance) + " h"
                             : std::string()) +
                        "), " + std::to_string(stats.seconds) + " s");
        smooth_free_vertices(model, name, bad ? TetShapeScan{} : std::move(scan));
        if (options_.verbosity > 0 && stats.bad_after > 0) report_bad_tets(model, name, h, mesher == "adaptive");
    }
}

// The largest `resolution = N` written in a volume value (on a volume, or
// on a surface_mesh it reads), to point a diagnostic at; null if none.
const DValue* resolution_setting(const DValue& value) {
    const Node* node = as_node(value);
    if (!node) return nullptr;
    const DValue* best = nullptr;
    auto consider = [&](const DValue* d) {
        if (d && d->is_number() && (!best || d->as_number() > best->as_number())) best = d;
    };
    if (node->builtin == "volume" || node->builtin == "surface_mesh") consider(node->arg("resolution"));
    for (const auto& [key, arg] : node->args)
        if (as_node(arg)) consider(resolution_setting(arg));
    return best;
}

const TetModel& Realizer::model(const DValue& value, const std::string& name) {
    const Node& node = require_node(value, "volume");
    auto it = model_cache_.find(&node);
    if (it != model_cache_.end()) return it->second;

    TetModel model;
    if (node.builtin == "load") {
        model = guarded(node.range, [&] { return read_model(std::get<std::string>(node.arg("file")->data)); });
    } else {
        Scene scene;
        scene.precedence = volumes(value);
        scene.materials = materials_;
        SamplingOptions sampling;
        if (options_.resolution > 0) {
            sampling.resolution = options_.resolution;
            // a volume's own resolution wins (sample_scene): say so, or
            // --resolution silently does nothing
            int set = 0;
            for (const LayeredVolume& v : scene.precedence)
                if (v.resolution) set = std::max(set, *v.resolution);
            if (set > 0 && set != options_.resolution) {
                const DValue* at = resolution_setting(value);
                diags_.warning(at ? at->range : node.range,
                               "this resolution = " + std::to_string(set) + " overrides --resolution " +
                                   std::to_string(options_.resolution) +
                                   " (the scene is sampled at the largest resolution its volumes set; remove it for "
                                   "--resolution to apply)");
            }
        }
        sampling.max_memory = options_.max_memory;
        const bool adaptive = mesher_of(node) == "adaptive";
        if (adaptive) sampling.tets_per_cell = 0;  // mesh_lattice checks the graded lattice's own count
        SampledScene sampled = guarded(node.range, [&] { return sample_scene(scene, sampling); });
        warn_thin_layers(scene, sampled.grid.h, adaptive);
        LatticeOptions lattice;
        lattice.progress = options_.verbosity > 0;
        lattice.adaptive = adaptive;
        lattice.max_memory = options_.max_memory;
        lattice.fit_interfaces = options_.fit_interfaces;
        const bool graded_kind = options_.lattice == "bisection" || options_.lattice == "octree";
        if (lattice.adaptive && options_.lattice == "five")
            diags_.warning(node.range, "--lattice five has no effect with mesher = adaptive, whose lattice is graded; "
                                       "use --lattice bisection or octree");
        if (!lattice.adaptive && graded_kind)
            diags_.warning(node.range, "--lattice " + options_.lattice +
                                           " has an effect with mesher = adaptive only; this volume is meshed on the "
                                           "uniform BCC lattice");
        if (options_.lattice == "five") lattice.kind = LatticeKind::Five;
        if (options_.lattice == "bcc") lattice.kind = LatticeKind::Bcc;
        if (options_.lattice == "bisection") lattice.adaptive_lattice = AdaptiveLattice::Bisection;
        if (options_.lattice == "octree") lattice.adaptive_lattice = AdaptiveLattice::Octree;
        LatticeStats stats;
        // mesher = adaptive with a tet count and no accuracy: the accuracy
        // chosen for the count (lattice_for_count.h), the rest simplified
        const std::size_t target = adaptive ? target_of(node) : 0;
        CountSearch search;
        model = guarded(node.range, [&] {
            return target > 0 ? mesh_lattice_for_count(sampled, scene.materials, lattice, target, &stats, &search)
                              : mesh_lattice(sampled, scene.materials, lattice, &stats);
        });
        if (search.accuracy > 0 && options_.verbosity > 1)
            report_note("strata: " + name + ": tets = " + std::to_string(target) + ": accuracy " +
                        lang::number_text(search.accuracy) + " (" + lang::number_text(search.accuracy / sampled.grid.h) +
                        " h) for the adaptive lattice, " + std::to_string(model.num_tets()) + " tets (" +
                        std::to_string(search.first_tets) + " with every interface at the lattice spacing; " +
                        std::to_string(search.lattices) + " lattices tried)");
        warn_hidden_features(stats, scene.materials, sampled.grid.h, adaptive);
        finish_mesh(model, node, name, sampled.grid.h, stats.min_accuracy);
        if (options_.verbosity > 1)
            report_note("strata: " + name + ": " +
                        (stats.adaptive_lattice == AdaptiveLattice::Octree      ? "octree lattice "
                         : stats.adaptive_lattice == AdaptiveLattice::Bisection ? "bisection lattice "
                                                                                : "lattice ") +
                        std::to_string(sampled.grid.nx) + "x" +
                        std::to_string(sampled.grid.ny) + "x" + std::to_string(sampled.grid.nz) + ", " +
                        std::to_string(model.num_tets()) + " tets, " + std::to_string(model.num_vertices()) +
                        " vertices; " + std::to_string(stats.warped) + " vertices warped or slid onto a cut, refused: " +
                        std::to_string(stats.warp_refused_pinch) + " would pinch the cut, " +
                        std::to_string(stats.warp_refused_inversion) + " would invert a tet, " +
                        std::to_string(stats.warp_refused_other_level) + " would cross another level, " +
                        std::to_string(stats.warp_refused_incomplete) + " at the lattice's edge; " +
                        std::to_string(stats.interface_fit_moved) + " of " + std::to_string(stats.interface_fit_candidates) +
                        " interface vertices fitted to their level sets");
        if (model.num_tets() == 0)
            strata::warn(name + ": the model has no tetrahedra (no layer gives any material inside the lattice)");
    }
    return model_cache_.emplace(&node, std::move(model)).first->second;
}

// --- outputs -----------------------------------------------------------------

struct OutputRequest {
    std::string name;  // empty: the last model
    std::string path;
};

std::vector<OutputRequest> parse_outputs(const RunOptions& options, const lang::Program& program) {
    std::vector<OutputRequest> out;
    for (const std::string& o : options.outputs) {
        auto eq = o.find('=');
        if (eq != std::string::npos && eq > 0 && program.global(o.substr(0, eq)))
            out.push_back({o.substr(0, eq), o.substr(eq + 1)});
        else if (eq != std::string::npos && eq > 0 && o.find('/') > eq && o.find('.') > eq)
            throw BindError({}, "-o " + o + ": the script defines no model named '" + o.substr(0, eq) + "'", 64);
        else
            out.push_back({"", o});
    }
    return out;
}

// The model `-o FILE` writes: the last one the scripts define or operate on.
std::optional<std::pair<std::string, const DValue*>> last_model(const lang::Program& program) {
    std::optional<std::pair<std::string, const DValue*>> last;
    for (auto& [name, value] : program.globals)
        if (value.type == lang::Type::Volume) last = {name, &value};
    if (!program.operations.empty())
        for (auto it = program.operations.rbegin(); it != program.operations.rend(); ++it) {
            auto m = it->args.find("model");
            if (m != it->args.end() && as_node(m->second)) {
                const Node* n = as_node(m->second);
                return std::make_pair(n->assigned_name.empty() ? std::string("model") : n->assigned_name, &m->second);
            }
        }
    return last;
}

void write_output(const TetModel& model, const std::string& path) {
    Progress bar("writing", 1);  // shows the export's elapsed time on a terminal
    std::string ext = std::filesystem::path(path).extension().string();
    if (ext == ".png") {
        RenderOptions render;
        render.width = 640;
        render.height = 480;
        render_overview_png(model, path, render);
    } else {
        write_model(model, path);
    }
    bar.advance();
}

}  // namespace

int realize_and_run(const lang::Program& program, const RunOptions& options, lang::DiagnosticEngine& diags) {
    if (options.verbosity == 0) Progress::set_enabled(false);
    try {
        Realizer realizer(program, options, diags);
        std::vector<OutputRequest> outputs = parse_outputs(options, program);

        // Operations, in script order.
        for (const lang::Operation& op : program.operations) {
            if (op.tool == "save") {
                const DValue& m = op.args.at("model");
                const std::string& file = std::get<std::string>(op.args.at("file").data);
                const Node* n = as_node(m);
                const TetModel& model = realizer.model(m, n && !n->assigned_name.empty() ? n->assigned_name : "model");
                guarded(op.range, [&] { write_output(model, file); return 0; });
                continue;
            }
            throw BindError(op.range, "the tool '" + op.tool + "' is not implemented yet", 70,
                            "tools arrive with the operators; 'strata check' accepts this script");
        }

        for (const std::string& dir : options.surfaces_dirs) {
            auto last = last_model(program);
            if (!last) throw BindError({}, "--surfaces " + dir + ": the scripts define no model", 65);
            const TetModel& model = realizer.model(*last->second, last->first);
            std::vector<std::string> files =
                guarded(last->second->range, [&] { return write_surfaces(model, dir); });
            if (options.verbosity > 0)
                report_note("strata: wrote " + std::to_string(files.size()) + " surfaces of " + last->first + " into " +
                            dir);
        }
        if (outputs.empty() && options.dump_fields.empty() && options.surfaces_dirs.empty()) {
            if (options.verbosity > 0)
                report_note("strata: nothing to write (give -o FILE to write the model)");
        }
        for (const std::string& name : options.dump_fields) {
            const DValue* value = program.global(name);
            if (!value) throw BindError({}, "--dump-field " + name + ": the script defines no value named '" + name + "'", 64);
            if (outputs.empty()) throw BindError({}, "--dump-field " + name + " needs -o FILE.vdb", 64);
            dump_field(realizer.fields(), *value, name, outputs.front().path, options);
            outputs.erase(outputs.begin());
        }
        for (const OutputRequest& out : outputs) {
            const DValue* value = nullptr;
            std::string name = out.name;
            if (name.empty()) {
                auto last = last_model(program);
                if (!last) throw BindError({}, "-o " + out.path + ": the scripts define no model to write", 65);
                name = last->first;
                value = last->second;
            } else {
                value = program.global(name);
                if (value->type != lang::Type::Volume)
                    throw BindError(value->range, "-o " + name + "=" + out.path + ": '" + name + "' is a " +
                                                      lang::type_name(value->type) + ", not a model",
                                    64);
            }
            const TetModel& model = realizer.model(*value, name);
            guarded(value->range, [&] { write_output(model, out.path); return 0; });
            if (options.verbosity > 0)
                report_note("strata: wrote " + out.path + " (" + name + ": " + std::to_string(model.num_tets()) +
                            " tets, " + std::to_string(model.num_vertices()) + " vertices)");
        }
        return 0;
    } catch (const BindError& e) {
        if (e.message.empty()) return e.code;  // already reported (compile errors)
        auto& d = diags.error(e.range, e.message);
        if (!e.hint.empty()) d.notes.push_back({{}, e.hint});
        return e.code;
    } catch (const NativeCallError& e) {
        BindError b = NativeBinder::located(program, e);
        auto& d = diags.error(b.range, b.message);
        if (!b.hint.empty()) d.notes.push_back({{}, b.hint});
        return b.code;
    } catch (const RuntimeError& e) {
        diags.error({}, e.what());
        return exit_code_for_kind(e.kind());
    } catch (const std::bad_alloc&) {
        diags.error({}, "out of memory; lower --resolution or --max-memory");
        return 70;
    } catch (const std::exception& e) {
        diags.error({}, std::string("internal error: ") + e.what());
        return 70;
    }
}

}  // namespace strata::cli
