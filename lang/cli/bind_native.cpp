#include "lang/cli/bind_native.h"

#include <cstdio>
#include <regex>
#include <set>

#include "lang/cli/compiler_diagnostics.h"
#include "lang/cpp_block.h"

namespace strata::cli {
namespace {

const lang::CppFunctionRef* find_ref(const lang::Program& program, const std::string& name) {
    for (const lang::CppFunctionRef& f : program.cpp_functions)
        if (f.name == name) return &f;
    return nullptr;
}

// The script's definition of `ref` as the code generator needs it.
bool source_of(const lang::CppFunctionRef& ref, NativeFunctionSource* out, lang::SourceRange* name_range) {
    if (!ref.range.valid()) return false;
    const lang::SourceFile& file = *ref.range.file;
    lang::CppScan scan = lang::scan_cpp_function(file, ref.range.begin);
    if (scan.status != lang::CppScan::Status::Ok || !scan.function) return false;
    const lang::CppFunction& f = *scan.function;
    out->name = f.name;
    out->return_type = f.return_type;
    out->file = file.path();
    out->line = ref.range.line();
    out->column = ref.range.column();
    out->source = std::string(ref.range.text());
    for (const lang::CppParam& p : f.params) {
        NativeParam np;
        np.type = p.type;
        np.name = p.name;
        np.default_text = p.default_text;
        if (!p.default_text.empty() && p.range.valid() && p.range.end >= p.default_text.size()) {
            std::size_t at = p.range.end - p.default_text.size();
            if (file.text().compare(at, p.default_text.size(), p.default_text) == 0) {
                np.default_line = file.line_of(at);
                np.default_column = file.column_of(at);
            }
        }
        out->params.push_back(np);
    }
    *name_range = f.name_range;
    return true;
}

const char* kind_text(NativeKind k) {
    switch (k) {
    case NativeKind::Substance: return "a procedural substance 'Material* F(Vec3f &p, ...)'";
    case NativeKind::Scalar: return "a scalar function 'float F(Vec3f &p, ...)'";
    case NativeKind::Bounds: return "a bounds function 'void F(Vec3f &lo, Vec3f &hi, ...)'";
    case NativeKind::Tool: return "a tool 'void F(Model *model, ...)'";
    case NativeKind::Other: return "a helper function";
    }
    return "?";
}

}  // namespace

NativeBinder::NativeBinder(const lang::Program& program, const RunOptions& options, lang::DiagnosticEngine& diags,
                           MaterialOf material_of, NativeBuildOptions build)
    : program_(program), options_(options), diags_(diags), material_of_(std::move(material_of)), build_(std::move(build)) {
    for (const lang::CppFunctionRef& ref : program_.cpp_functions) {
        NativeFunctionSource s;
        lang::SourceRange r;
        names_[ref.name] = source_of(ref, &s, &r) ? r : ref.range;
    }
    if (!build_.log && options_.verbosity >= 2)
        build_.log = [](const std::string& line) { std::fprintf(stderr, "strata: %s\n", line.c_str()); };
}

bool NativeBinder::is_native(const lang::DValue& v) const {
    if (std::holds_alternative<lang::CppFunctionRef>(v.data)) return true;
    const lang::Node* n = as_node(v);
    return n && find_ref(program_, n->builtin) != nullptr;
}

NativeBinder::Use NativeBinder::use_of(const lang::DValue& v) const {
    Use u;
    u.range = v.range;
    if (auto* ref = std::get_if<lang::CppFunctionRef>(&v.data)) {
        u.name = ref->name;
    } else if (const lang::Node* n = as_node(v); n && find_ref(program_, n->builtin)) {
        u.name = n->builtin;
        u.node = n;
        if (!u.range.valid()) u.range = n->range;
    } else {
        throw BindError(v.range, "internal error: expected a C++ function of the script", 70);
    }
    return u;
}

lang::SourceRange NativeBinder::name_range(const std::string& function) const {
    auto it = names_.find(function);
    return it == names_.end() ? lang::SourceRange{} : it->second;
}

void NativeBinder::ensure_module(const Use& use) {
    if (module_) return;
    if (!options_.native) {
        BindError e(use.range,
                    "'" + use.name + "' is a C++ function of the script; --no-native does not compile C++ functions",
                    65, "run without --no-native to compile and use it");
        throw e;
    }
    std::vector<NativeFunctionSource> sources;
    CompilerSources where;
    for (const lang::CppFunctionRef& ref : program_.cpp_functions) {
        NativeFunctionSource s;
        lang::SourceRange r;
        if (!source_of(ref, &s, &r)) continue;
        where.files[s.file] = ref.range.file;
        where.functions[s.name] = r;
        sources.push_back(std::move(s));
    }
    try {
        module_ = NativeModule::build(sources, build_);
    } catch (const NativeCompileError& e) {
        report_compiler_output(e.output(), where, diags_);
        throw BindError(use.range, "", 65);
    } catch (const RuntimeError& e) {
        throw BindError(use.range, e.what(), exit_code_for_kind(e.kind()));
    }
    env_ = std::make_shared<NativeEnvironment>(module_);
    fill_environment();
}

// What Lookup("NAME") and LookupFloat("NAME") can see: the numbers of the
// script, and the materials the functions name (all material globals if a
// name is computed at run time). Materials are resolved only when named, so
// the model's material table gets no material the script does not use.
void NativeBinder::fill_environment() {
    static const std::regex literal(R"re(\bLookup\s*\(\s*"([^"\\]*)"\s*\))re");
    static const std::regex any(R"re(\bLookup\s*\()re");
    std::set<std::string> named;
    bool computed = false;
    for (const lang::CppFunctionRef& ref : program_.cpp_functions) {
        std::string src(ref.range.text());
        std::size_t all = 0, literal_count = 0;
        for (auto it = std::sregex_iterator(src.begin(), src.end(), literal); it != std::sregex_iterator(); ++it) {
            named.insert((*it)[1].str());
            ++literal_count;
        }
        for (auto it = std::sregex_iterator(src.begin(), src.end(), any); it != std::sregex_iterator(); ++it) ++all;
        if (all > literal_count) computed = true;
    }
    for (const auto& [name, value] : program_.globals) {
        if (value.is_number()) {
            env_->add_number(name, value.as_number());
            continue;
        }
        const lang::Node* n = as_node(value);
        bool material = n && n->builtin == "material";
        if (material && (computed || named.count(name))) {
            env_->add_material(name, material_of_(std::get<lang::NodePtr>(value.data)));
        } else if (!material) {
            env_->add_non_material(name, std::string("a ") + lang::type_name(value.type));
        }
    }
}

NativeArgValue NativeBinder::convert(const NativeFunction& fn, const NativeParam& p, const lang::DValue& v,
                                     const Use& use) {
    NativeArgValue a;
    if (!v.range.valid()) return a;  // left out: the C++ default
    a.given = true;
    lang::SourceRange at = v.range;
    auto wrong = [&](const std::string& what) {
        return BindError(at, "cannot pass " + what + " to '" + p.name + "' of '" + fn.name + "' (C++ type '" + p.type +
                                 "')",
                         65);
    };
    switch (native_arg_type(p.type)) {
    case NativeArgType::Number:
        if (!v.is_number()) throw wrong(std::string("a ") + lang::type_name(v.type));
        a.num[0] = v.as_number();
        break;
    case NativeArgType::Vec3: {
        auto* xyz = std::get_if<std::array<double, 3>>(&v.data);
        if (!xyz) throw wrong(std::string("a ") + lang::type_name(v.type));
        for (int i = 0; i < 3; ++i) a.num[i] = (*xyz)[i];
        break;
    }
    case NativeArgType::String: {
        auto* s = std::get_if<std::string>(&v.data);
        if (!s) throw wrong(std::string("a ") + lang::type_name(v.type));
        a.str = *s;
        break;
    }
    case NativeArgType::Material: {
        if (std::holds_alternative<std::monostate>(v.data)) break;  // nothing
        auto* n = std::get_if<lang::NodePtr>(&v.data);
        if (!n || !*n || (*n)->builtin != "material") throw wrong(std::string("a ") + lang::type_name(v.type));
        a.material = env_->material_handle(material_of_(*n));
        break;
    }
    case NativeArgType::MaterialList:
    case NativeArgType::MaterialListPtr: {
        if (std::holds_alternative<std::monostate>(v.data)) {
            a.given = false;  // NULL / nothing: the default (normally NULL)
            break;
        }
        const lang::DList* items = std::get_if<lang::DList>(&v.data);
        lang::DList single;
        if (!items) {
            single.push_back(v);
            items = &single;
        }
        for (const lang::DValue& item : *items) {
            auto* n = std::get_if<lang::NodePtr>(&item.data);
            if (!n || !*n || (*n)->builtin != "material") {
                at = item.range.valid() ? item.range : v.range;
                throw wrong(std::string("a ") + lang::type_name(item.type));
            }
            a.materials.push_back(env_->material_handle(material_of_(*n)));
        }
        break;
    }
    case NativeArgType::Opaque: throw wrong("a script value");
    }
    (void)use;
    return a;
}

std::shared_ptr<const NativeCall> NativeBinder::call(const lang::DValue& v, NativeKind expected) {
    Use use = use_of(v);
    ensure_module(use);
    const NativeFunction* fn = module_->find(use.name);
    if (!fn) {
        for (const std::string& x : module_->excluded())
            if (x == use.name)
                throw BindError(use.range,
                                "'" + use.name + "' uses the tool API (Model, Particle, ...), which is not available yet",
                                65);
        throw BindError(use.range, "internal error: C++ function '" + use.name + "' is not in the native module", 70);
    }
    if (fn->kind != expected) {
        BindError e(use.range, "'" + use.name + "' is " + kind_text(fn->kind) + ", but " + kind_text(expected) +
                                   " is needed here",
                    65);
        throw e;
    }
    std::vector<NativeArgValue> args;
    for (const NativeParam& p : fn->params) {
        const lang::DValue* dv = use.node ? use.node->arg(p.name) : nullptr;
        args.push_back(dv ? convert(*fn, p, *dv, use) : NativeArgValue{});
    }
    try {
        return std::make_shared<NativeCall>(module_, *fn, env_, std::move(args));
    } catch (const NativeCallError& e) {
        throw located(e);
    }
}

FieldPtr NativeBinder::scalar_field(const lang::DValue& v) {
    std::shared_ptr<const NativeCall> c = call(v, NativeKind::Scalar);
    try {
        return make_native_field(c);  // evaluates NAME_bounds, if defined
    } catch (const NativeCallError& e) {
        throw located(e);
    }
}

Substance NativeBinder::substance(const lang::DValue& v) { return make_native_substance(call(v, NativeKind::Substance)); }

BindError NativeBinder::located(const NativeCallError& e) const {
    return BindError(name_range(e.function()), "C++ function '" + e.function() + "' " + e.problem(), 70);
}

BindError NativeBinder::located(const lang::Program& program, const NativeCallError& e) {
    lang::SourceRange at;
    if (const lang::CppFunctionRef* ref = find_ref(program, e.function())) {
        NativeFunctionSource s;
        if (!source_of(*ref, &s, &at)) at = ref->range;
    }
    return BindError(at, "C++ function '" + e.function() + "' " + e.problem(), 70);
}

}  // namespace strata::cli
