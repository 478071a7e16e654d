// THE built-in table. Every built-in is declared here once; argument checking,
// `strata doc` and docs/reference.md are all derived from it.
//
// Physical defaults for materials are SI units (kg/m^3, Pa); they describe a
// generic stiff solid so an unspecified material still simulates sensibly.
#include "lang/builtins.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace strata::lang {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// --- small declaration helpers -------------------------------------------
ParamSpec req(std::string name, Type t, std::string doc) {
    ParamSpec p;
    p.name = std::move(name);
    p.type = t;
    p.kind = ParamKind::Required;
    p.doc = std::move(doc);
    return p;
}
ParamSpec def(std::string name, Type t, std::string value, std::string doc) {
    ParamSpec p = req(std::move(name), t, std::move(doc));
    p.kind = ParamKind::Default;
    p.default_text = std::move(value);
    return p;
}
ParamSpec opt(std::string name, Type t, std::string doc) {
    ParamSpec p = req(std::move(name), t, std::move(doc));
    p.kind = ParamKind::Optional;
    return p;
}
ParamSpec list_of(ParamSpec p, Type element) {
    p.type = Type::List;
    p.element = element;
    return p;
}
ParamSpec bounded(ParamSpec p, double lo, double hi, bool lo_exclusive = false, bool hi_exclusive = false) {
    p.min = lo;
    p.max = hi;
    p.min_exclusive = lo_exclusive;
    p.max_exclusive = hi_exclusive;
    return p;
}
ParamSpec positive(ParamSpec p) { return bounded(std::move(p), 0.0, kInf, true); }
ParamSpec non_negative(ParamSpec p) { return bounded(std::move(p), 0.0, kInf); }
ParamSpec input_file(std::string doc) {
    ParamSpec p = req("file", Type::String, std::move(doc));
    p.role = StringRole::InputFile;
    return p;
}
ParamSpec choice(ParamSpec p, std::vector<std::string> choices) {
    p.role = StringRole::Choice;
    p.choices = std::move(choices);
    return p;
}
ParamSpec variadic(std::string stem, Type t, int min_count, std::string doc) {
    ParamSpec p = req(std::move(stem), t, std::move(doc));
    p.variadic = true;
    p.min_count = min_count;
    return p;
}
ParamSpec velocity_param() {
    return def("velocity", Type::Velocity, "1.0",
               "interface velocity: isosurfaces are spaced further apart where it is higher");
}
ParamSpec model_param() { return req("model", Type::Model, "the model the tool modifies"); }

BuiltinSpec make(std::string name, Type result, Category cat, std::string doc, std::vector<ParamSpec> params) {
    BuiltinSpec b;
    b.name = std::move(name);
    b.result = result;
    b.category = cat;
    b.doc = std::move(doc);
    b.params = std::move(params);
    b.operation = cat == Category::Tool;
    return b;
}
// A field built-in: every one of them takes velocity = 1.0 last.
BuiltinSpec field(std::string name, std::string doc, std::vector<ParamSpec> params,
                  Type result = Type::DistanceField) {
    params.push_back(velocity_param());
    return make(std::move(name), result, Category::Field, std::move(doc), std::move(params));
}

std::vector<BuiltinSpec> build_table() {
    std::vector<BuiltinSpec> t;
    const Type F = Type::Float, I = Type::Integer, V = Type::Vec3, S = Type::String;

    // --- materials ---------------------------------------------------------
    {
        ParamSpec name = req("name", S, "the material's name, written into output files");
        name.kind = ParamKind::AssignedName;
        t.push_back(make("material", Type::Material, Category::Material,
                         "a material: rendering and simulation parameters (unspecified ones get defaults)",
                         {name,
                          bounded(def("color", V, "{ 0.8 0.8 0.8 }", "diffuse colour: red green blue"), 0, 1),
                          positive(def("density", F, "1000", "mass density in kg/m^3")),
                          positive(def("youngs_modulus", F, "1.0e9", "Young's modulus (stiffness) in Pa")),
                          bounded(def("poisson_ratio", F, "0.3", "Poisson's ratio"), 0, 0.5, false, true),
                          non_negative(def("toughness", F, "1.0e6",
                                           "fracture threshold: the principal stress (Pa) at which it cracks")),
                          bounded(def("shininess", F, "0.0", "specular shininess for rendering"), 0, 1),
                          non_negative(opt("accuracy", F,
                              "mesher = adaptive: how far every interface of this material may stray from the level "
                              "sets where tets stay coarse (distance units; with a layer's or volume's, the stricter); "
                              "0 keeps them at the lattice spacing"))}));
    }

    // --- layers ------------------------------------------------------------
    for (const char* which : {"interior_layer", "exterior_layer"}) {
        bool interior = std::string(which) == "interior_layer";
        t.push_back(make(which, Type::Layer, Category::Layer,
                         interior ? "a layer of material inside the surface, from the surface inward"
                                  : "a layer of material outside the surface, from the surface outward",
                         {req("material", Type::Substance, "what the layer is made of: a material, a procedure, or nothing"),
                          positive(def("thickness", Type::Thickness, "1.0",
                              interior ? "thickness in distance units, or fill for the rest of the interior"
                                       : "thickness in distance units")),
                          opt("velocity", Type::Velocity,
                              "sugar: a velocity for this layer and the ones after it (desugared into nested volumes)"),
                          non_negative(opt("accuracy", F,
                              "mesher = adaptive: how far this layer's boundaries may stray from the level sets "
                              "where tets stay coarse (distance units); 0 keeps them at the lattice spacing"))}));
    }

    // --- distance fields -----------------------------------------------------
    t.push_back(field("surface_mesh", "signed distance to a closed triangle mesh (OBJ, OFF, PLY, STL)",
                      {input_file("the mesh file"),
                       bounded(opt("resolution", I, "grid cells along the longest side of this field"), 1, kInf)}));
    t.push_back(field("union", "union (minimum) of distance fields",
                      {variadic("distance_field", Type::DistanceField, 2, "the fields to combine")}));
    t.push_back(field("intersection", "intersection (maximum) of distance fields",
                      {variadic("distance_field", Type::DistanceField, 2, "the fields to combine")}));
    t.push_back(field("difference", "the first field minus the second: max(d1, -d2)",
                      {req("distance_field_1", Type::DistanceField, "the shape to cut from"),
                       req("distance_field_2", Type::DistanceField, "the shape cut away")}));
    t.push_back(field("from_volume_surface", "distance to the outermost surface of a volume",
                      {req("volume", Type::Volume, "the volume whose outer surface starts the field")}));
    t.push_back(field("sphere", "signed distance to a sphere",
                      {def("center", V, "{ 0 0 0 }", "centre point"),
                       positive(def("radius", F, "1.0", "radius"))}));
    t.push_back(field("box", "signed distance to an axis-aligned box",
                      {def("center", V, "{ 0 0 0 }", "centre point"),
                       positive(def("size", V, "{ 1 1 1 }", "edge lengths along x, y and z"))}));
    t.push_back(field("cylinder", "signed distance to a capped cylinder",
                      {def("center", V, "{ 0 0 0 }", "centre point (middle of the axis)"),
                       def("axis", V, "{ 0 1 0 }", "direction of the axis"),
                       positive(def("radius", F, "0.5", "radius")),
                       positive(def("height", F, "1.0", "length along the axis"))}));
    t.push_back(field("torus", "signed distance to a torus",
                      {def("center", V, "{ 0 0 0 }", "centre point"),
                       def("axis", V, "{ 0 1 0 }", "axis of revolution"),
                       positive(def("major_radius", F, "1.0", "distance from the centre to the tube's centre")),
                       positive(def("minor_radius", F, "0.25", "radius of the tube"))}));
    t.push_back(field("plane", "signed distance to a plane; the inside is opposite the normal",
                      {def("point", V, "{ 0 0 0 }", "a point on the plane"),
                       def("normal", V, "{ 0 1 0 }", "outward normal")}));
    t.push_back(field("capsule", "signed distance to a capsule (a segment swept by a sphere)",
                      {def("a", V, "{ 0 0 0 }", "first end of the segment"),
                       def("b", V, "{ 0 1 0 }", "second end of the segment"),
                       positive(def("radius", F, "0.25", "radius"))}));
    t.push_back(field("superellipsoid", "|x/rx|^ex + |y/ry|^ey + |z/rz|^ez = 1, as an approximate distance",
                      {def("center", V, "{ 0 0 0 }", "centre point"),
                       positive(def("radii", V, "{ 1 1 1 }", "semi-axes rx ry rz")),
                       positive(def("exponents", V, "{ 2 2 2 }", "exponents ex ey ez (2 2 2 is an ellipsoid)"))}));
    t.push_back(field("scale", "a distance field scaled uniformly about the origin",
                      {req("distance_field", Type::DistanceField, "the field to scale"),
                       positive(def("factor", F, "1.0", "scale factor"))}));
    t.push_back(field("translate", "a distance field moved by an offset",
                      {req("distance_field", Type::DistanceField, "the field to move"),
                       def("offset", V, "{ 0 0 0 }", "translation")}));
    t.push_back(field("rotate", "a distance field rotated about an axis through the origin",
                      {req("distance_field", Type::DistanceField, "the field to rotate"),
                       def("axis", V, "{ 0 1 0 }", "rotation axis"),
                       def("angle", F, "0.0", "angle in degrees, counter-clockwise about the axis")}));
    t.push_back(field("offset", "a distance field grown (positive) or shrunk (negative) by a distance",
                      {req("distance_field", Type::DistanceField, "the field to offset"),
                       def("distance", F, "0.0", "how far the surface moves outward")}));
    t.push_back(field("noise", "smooth gradient noise offset + amplitude * n(p / scale), n in [-1, 1]",
                      {positive(def("scale", F, "1.0", "feature size")),
                       def("amplitude", F, "1.0", "amplitude"),
                       def("offset", F, "0.0", "added constant (1.0 makes a velocity around 1)"),
                       def("seed", I, "0", "random seed")},
                      Type::Function));
    t.push_back(field("turbulence", "turbulence: offset + amplitude * sum over octaves of |n(2^i p / scale)| / 2^i",
                      {positive(def("scale", F, "1.0", "feature size of the first octave")),
                       def("amplitude", F, "1.0", "amplitude"),
                       bounded(def("octaves", I, "4", "number of octaves"), 1, 16),
                       def("offset", F, "0.0", "added constant (1.0 makes a velocity around 1)"),
                       def("seed", I, "0", "random seed")},
                      Type::Function));
    t.push_back(make("painted", Type::Velocity, Category::Field,
                     "a velocity painted on the surface mesh: min + (max - min) * attribute, attribute in 0..1",
                     {choice(def("attribute", S, "gray", "the mesh vertex attribute to read"),
                             {"quality", "red", "green", "blue", "gray"}),
                      positive(def("min", F, "0.5", "velocity where the attribute is 0")),
                      positive(def("max", F, "2.0", "velocity where the attribute is 1"))}));
    t.push_back(field("2D_EXTRUDE", "a 2D sketch (image) extruded along an axis",
                      {input_file("the sketch (PGM/PPM); pixels darker than threshold are inside"),
                       def("axis", V, "{ 0 1 0 }", "extrusion direction; the image lies across it, centred on it"),
                       positive(def("height", F, "1.0", "extrusion length, from the origin along the axis")),
                       bounded(def("threshold", F, "0.5", "grey level separating inside from outside"), 0, 1),
                       positive(def("size", F, "1.0", "width of the image's longer side in model units"))}));
    t.push_back(field("convex_hull", "signed distance to the convex hull of a mesh",
                      {input_file("the mesh file")}));

    // --- procedural substances ----------------------------------------------
    t.push_back(make("stripes", Type::Substance, Category::Substance,
                     "materials alternating in parallel slabs",
                     {def("axis", V, "{ 1 0 0 }", "direction across the stripes"),
                      positive(def("period", F, "0.4", "width of one stripe")),
                      def("offset", F, "0.0", "shift of the pattern along the axis"),
                      list_of(req("materials", Type::List, "the substances, in stripe order"), Type::Substance)}));
    t.push_back(make("noise_threshold", Type::Substance, Category::Substance,
                     "first material where noise is below threshold, second elsewhere",
                     {list_of(req("materials", Type::List, "two substances: below and above the threshold"),
                              Type::Substance),
                      bounded(def("threshold", F, "0.0", "noise level"), -1, 1),
                      positive(def("scale", F, "1.0", "noise feature size")),
                      def("seed", I, "0", "random seed")}));

    // --- volumes ------------------------------------------------------------
    t.push_back(make("volume", Type::Volume, Category::Volume, "a layered volume grown from a distance field",
                     {req("distance_field", Type::DistanceField, "the primary shape"),
                      req("layers", Type::Layers, "the layers, interior and exterior, from the surface out"),
                      bounded(opt("resolution", I, "grid cells along the longest side (overrides --resolution)"), 1, kInf),
                      bounded(opt("tets", I, "target number of tetrahedra, reached by the paper's simplification loop (flips, "
                                            "collapses, smoothing: 3-20 thousand tets a second); with mesher = adaptive and no "
                                            "accuracy set, the lattice's accuracy is first chosen so it starts near N (much "
                                            "faster, interfaces moved less); for far fewer tets than the uniform lattice makes, "
                                            "a lower resolution is faster still"),
                              1, kInf),
                      choice(opt("mesher", S, "tetrahedral mesher: lattice (paper §4.3, uniform), adaptive (graded lattice, "
                                                 "coarse away from interfaces, paper §4.4) or tetgen (TetGen on the lattice's interfaces)"),
                             {"lattice", "adaptive", "tetgen"}),
                      non_negative(opt("accuracy", F,
                          "mesher = adaptive: how far interfaces may stray from the level sets where tets stay coarse "
                          "(distance units; default 0: at the lattice spacing; a layer's own accuracy wins; with a material's, the stricter)"))}));
    t.push_back(make("precedence", Type::Volume, Category::Volume,
                     "volumes combined in order: each fills only space the earlier ones left empty",
                     {variadic("volume", Type::Volume, 2, "the volumes, highest precedence first")}));

    // --- tools (operations); defaults as in the paper's §3 ----------------------
    auto tool = [&](std::string name, std::string doc, std::vector<ParamSpec> params) {
        params.insert(params.begin(), model_param());
        t.push_back(make(std::move(name), Type::Nothing, Category::Tool, std::move(doc), std::move(params)));
    };
    tool("HAMMER", "a hammer-like force on the model (FEM deformation and fracture)",
         {def("position", V, "{ 0 0 0 }", "where the force is applied"),
          def("orientation", V, "{ 1 0 0 }", "direction of the force"),
          def("magnitude", F, "1.0", "strength of the force"),
          positive(def("size", F, "1.0", "radius of the Gaussian sphere the force is spread over")),
          list_of(opt("affects", Type::List, "the only materials that may change (all when left out)"),
                  Type::Material)});
    tool("POLISH", "removes clay around a point and blends nearby material toward SHINY_BRONZE",
         {def("position", V, "{ 0 0 0 }", "centre of the polished sphere"),
          positive(def("size", F, "1.0", "radius of the polished sphere"))});
    tool("WASH", "rain particles that run over the surface and wash dirt away",
         {non_negative(def("num_particles", I, "10000", "number of particles")),
          positive(def("particle_life", F, "1.0", "particle lifetime"))});
    tool("DIRT", "an even layer of dirt colour on the model's surface",
         {bounded(def("color", V, "{ 0.5 0.5 0.5 }", "dirt colour: red green blue"), 0, 1)});
    tool("ERODE", "particles that remove small spheres of material where the surface is exposed",
         {non_negative(def("num_particles", I, "2000", "number of particles"))});
    tool("LICHEN", "biological growth: lichen-coloured discoloration of top-facing surfaces",
         {non_negative(def("num_particles", I, "40000", "number of particles"))});

    // --- input / output -------------------------------------------------------
    t.push_back(make("load", Type::Volume, Category::IO, "a tetrahedral model saved earlier",
                     {input_file("the model file")}));
    {
        ParamSpec out = req("file", S, "where to write (relative to the working directory)");
        out.role = StringRole::OutputFile;
        BuiltinSpec save = make("save", Type::Nothing, Category::IO, "writes the model at this point of the script",
                                {model_param(), out});
        save.params[0].doc = "the model to write";
        save.operation = true;
        t.push_back(save);
    }
    return t;
}

}  // namespace

const char* category_name(Category c) {
    switch (c) {
    case Category::Material: return "material";
    case Category::Layer: return "layer";
    case Category::Field: return "field";
    case Category::Volume: return "volume";
    case Category::Substance: return "substance";
    case Category::Tool: return "tool";
    case Category::IO: return "io";
    }
    return "?";
}

const char* category_title(Category c) {
    switch (c) {
    case Category::Material: return "Materials";
    case Category::Layer: return "Layers";
    case Category::Field: return "Distance fields and scalar functions";
    case Category::Volume: return "Volumes";
    case Category::Substance: return "Procedural substances";
    case Category::Tool: return "Tools (operations)";
    case Category::IO: return "Input and output";
    }
    return "?";
}

const ParamSpec* BuiltinSpec::param(std::string_view key) const {
    for (auto& p : params)
        if (!p.variadic && p.name == key) return &p;
    return nullptr;
}

const std::vector<BuiltinSpec>& builtins() {
    static const std::vector<BuiltinSpec> table = build_table();
    return table;
}

const BuiltinSpec* find_builtin(std::string_view name) {
    for (auto& b : builtins())
        if (!b.operation && b.name == name) return &b;
    return nullptr;
}

const BuiltinSpec* find_operation(std::string_view name) {
    for (auto& b : builtins())
        if (b.operation && b.name == name) return &b;
    return nullptr;
}

std::vector<std::string> builtin_value_names() {
    std::vector<std::string> out;
    for (auto& b : builtins())
        if (!b.operation) out.push_back(b.name);
    return out;
}

std::vector<std::string> builtin_operation_names() {
    std::vector<std::string> out;
    for (auto& b : builtins())
        if (b.operation) out.push_back(b.name);
    return out;
}

std::string param_type_text(const ParamSpec& p) {
    if (p.role == StringRole::InputFile || p.role == StringRole::OutputFile) return "file";
    if (p.role == StringRole::Choice) {
        std::string s;
        for (auto& c : p.choices) s += (s.empty() ? "" : " | ") + c;
        return s;
    }
    if (p.type == Type::List) return std::string("list of ") + type_name(p.element);
    return type_name(p.type);
}

std::string param_default_text(const ParamSpec& p) {
    switch (p.kind) {
    case ParamKind::Required: return "(required)";
    case ParamKind::Optional: return "(optional)";
    case ParamKind::AssignedName: return "(the name it is assigned to)";
    case ParamKind::Default: return "= " + p.default_text;
    }
    return "";
}

std::string param_signature(const ParamSpec& p) {
    std::string name = p.variadic ? p.name + "_1 ... " + p.name + "_N" : p.name;
    std::string s = name + ": " + param_type_text(p);
    if (p.variadic) return s + " (N >= " + std::to_string(p.min_count) + ")";
    if (p.kind != ParamKind::Required) s += " " + param_default_text(p);
    return s;
}

std::string signature(const BuiltinSpec& b) {
    std::string s = b.name + " {";
    for (std::size_t i = 0; i < b.params.size(); ++i) s += (i ? ", " : " ") + param_signature(b.params[i]);
    return s + " }";
}

const ParamSpec* variadic_param(const BuiltinSpec& b, std::string_view key, int* index) {
    for (auto& p : b.params) {
        if (!p.variadic) continue;
        std::string stem = p.name + "_";
        if (key.size() <= stem.size() || key.substr(0, stem.size()) != stem) continue;
        std::string_view digits = key.substr(stem.size());
        if (digits.size() > 6 || digits[0] == '0') continue;
        if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
        if (index) *index = std::stoi(std::string(digits));
        return &p;
    }
    return nullptr;
}

}  // namespace strata::lang
