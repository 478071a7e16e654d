#include "lang/reference_doc.h"

#include <algorithm>
#include <sstream>

namespace strata::lang {
namespace {

const Category kOrder[] = {Category::Material, Category::Layer, Category::Field, Category::Volume,
                           Category::Substance, Category::Tool, Category::IO};

std::string param_display_name(const ParamSpec& p) {
    return p.variadic ? p.name + "_1 ... " + p.name + "_N" : p.name;
}

std::string default_column(const ParamSpec& p) {
    switch (p.kind) {
    case ParamKind::Required: return "required";
    case ParamKind::Optional: return "optional";
    case ParamKind::AssignedName: return "the name it is assigned to";
    case ParamKind::Default: return p.default_text;
    }
    return "";
}

std::string constraint(const ParamSpec& p) {
    std::string s;
    if (p.variadic) s = "at least " + std::to_string(p.min_count) + ", numbered from 1 without gaps";
    if (p.has_bounds()) {
        auto num = [](double x) {
            std::ostringstream o;
            o << x;
            return o.str();
        };
        bool lo = p.min != -std::numeric_limits<double>::infinity();
        bool hi = p.max != std::numeric_limits<double>::infinity();
        std::string b;
        if (lo && hi)
            b = std::string(p.min_exclusive ? "(" : "[") + num(p.min) + ", " + num(p.max) + (p.max_exclusive ? ")" : "]");
        else if (lo)
            b = std::string(p.min_exclusive ? "> " : ">= ") + num(p.min);
        else
            b = std::string(p.max_exclusive ? "< " : "<= ") + num(p.max);
        s += (s.empty() ? "" : "; ") + std::string("range ") + b;
    }
    return s;
}

}  // namespace

std::string reference_markdown() {
    std::ostringstream o;
    o << "# Strata language reference\n\n"
         "<!-- Generated from the built-in table (lang/builtins.cpp) by `strata doc --markdown`.\n"
         "     Do not edit: a test fails when this file is stale. -->\n\n"
         "Every built-in of the language, with its parameters. A call is written\n"
         "`name { key = value ... }`; keys may come in any order, and parameters with a\n"
         "default may be left out. See docs/language.md for the language itself.\n\n"
         "Values (the `name { ... }` functions below) and operations (tools, `save`) are\n"
         "separate namespaces: an operation is a top-level statement, never a value.\n\n"
         "## Types\n\n"
         "| type | written as |\n|---|---|\n"
         "| integer | `42` |\n"
         "| float | `0.10`, or an integer |\n"
         "| string | `\"text\"` |\n"
         "| file | `candy.obj` or `\"candy.obj\"`: looked for beside the script, then in each `-I DIR`, then in `STRATA_PATH` |\n"
         "| vec3 | `{ x y z }` (three numbers) |\n"
         "| material | `material { ... }` |\n"
         "| substance | a material, a procedural substance (`stripes`, `noise_threshold`), a C++ function `Material* F(Vec3f &p)`, or `nothing` |\n"
         "| thickness | a number, or `fill` (interior layers only) |\n"
         "| velocity | a number, a scalar function (`noise`, `turbulence`, a C++ `float F(Vec3f &p)`), or `painted { ... }` |\n"
         "| distance_field | a distance-field built-in, or a C++ function `float F(Vec3f &p)` |\n"
         "| function | a scalar function: usable as a distance_field or a velocity |\n"
         "| layer, layers | `interior_layer { ... }`, `exterior_layer { ... }`; layers is `{ layer ... }` |\n"
         "| volume | `volume { ... }`, `precedence { ... }`, `load { ... }` |\n"
         "| model | a volume that tools operate on |\n"
         "| list of T | `{ T ... }`; a single T is a list of one |\n\n";
    for (Category c : kOrder) {
        o << "## " << category_title(c) << "\n\n";
        for (const BuiltinSpec& b : builtins()) {
            if (b.category != c) continue;
            o << "### `" << b.name << "`\n\n" << b.doc << ".\n\n";
            o << "```\n" << signature(b) << "\n```\n\n";
            if (b.operation)
                o << "Operation (a top-level statement).\n\n";
            else
                o << "Result: " << type_name(b.result) << ".\n\n";
            o << "| parameter | type | default | description |\n|---|---|---|---|\n";
            for (const ParamSpec& p : b.params) {
                std::string doc = p.doc;
                std::string extra = constraint(p);
                if (!extra.empty()) doc += " (" + extra + ")";
                o << "| `" << param_display_name(p) << "` | " << param_type_text(p) << " | "
                  << (p.kind == ParamKind::Default ? std::string(1, '`').append(default_column(p)).append(1, '`')
                                                   : default_column(p))
                  << " | "
                  << doc << " |\n";
            }
            o << "\n";
        }
    }
    return o.str();
}

std::string builtin_text(const BuiltinSpec& b) {
    std::ostringstream o;
    o << signature(b) << "\n";
    o << "  " << b.doc << "\n";
    o << "  " << (b.operation ? std::string("operation") : std::string("result: ") + type_name(b.result))
      << "; category: " << category_name(b.category) << "\n\n";
    std::size_t wn = 0, wt = 0, wd = 0;
    for (auto& p : b.params) {
        wn = std::max(wn, param_display_name(p).size());
        wt = std::max(wt, param_type_text(p).size());
        wd = std::max(wd, default_column(p).size());
    }
    for (auto& p : b.params) {
        std::string n = param_display_name(p), t = param_type_text(p), d = default_column(p);
        std::string doc = p.doc;
        std::string extra = constraint(p);
        if (!extra.empty()) doc += " (" + extra + ")";
        o << "  " << n << std::string(wn - n.size() + 2, ' ') << t << std::string(wt - t.size() + 2, ' ') << d
          << std::string(wd - d.size() + 2, ' ') << doc << "\n";
    }
    return o.str();
}

std::string builtin_list_text() {
    std::ostringstream o;
    std::size_t w = 0;
    for (auto& b : builtins()) w = std::max(w, b.name.size());
    for (Category c : kOrder) {
        o << category_title(c) << ":\n";
        for (auto& b : builtins())
            if (b.category == c) o << "  " << b.name << std::string(w - b.name.size() + 2, ' ') << b.doc << "\n";
    }
    o << "\n'strata doc NAME' describes one built-in.\n";
    return o.str();
}

}  // namespace strata::lang
