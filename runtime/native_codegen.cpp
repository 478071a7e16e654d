#include "runtime/native_codegen.h"

#include <cctype>
#include <set>
#include <sstream>

namespace strata {
namespace {

std::string trim(const std::string& s) {
    std::size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// Identifiers of a type spelling, in order.
std::vector<std::string> identifiers(const std::string& t) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : t) {
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
            cur += c;
        } else if (!cur.empty()) {
            out.push_back(cur);
            cur.clear();
        }
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
}

// "const Vec3f &" -> "Vec3f", "unsigned int" -> "unsignedint": the words
// and symbols of the type without const, references or spaces.
std::string base_type(const std::string& t) {
    std::string out, word;
    auto flush = [&] {
        if (!word.empty() && word != "const") out += word;
        word.clear();
    };
    for (char c : t) {
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
            word += c;
            continue;
        }
        flush();
        if (c != '&' && !std::isspace(static_cast<unsigned char>(c))) out += c;
    }
    flush();
    return out;
}

// The type of the local variable that holds an argument: the written type
// without references.
std::string local_type(const std::string& t) {
    std::string s;
    for (char c : t)
        if (c != '&') s += c;
    return trim(s);
}

bool is_number_type(const std::string& base) {
    static const std::set<std::string> numbers = {
        "float", "double", "int", "long", "longlong", "short", "unsigned", "unsignedint", "unsignedlong",
        "unsignedlonglong", "unsignedshort", "signed", "signedint", "size_t", "std::size_t", "bool", "char"};
    return numbers.count(base) > 0;
}

std::string c_string(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
        switch (c) {
        case '\\': out += "\\\\"; break;
        case '"': out += "\\\""; break;
        case '\n': out += "\\n"; break;
        case '\r': out += "\\r"; break;
        case '\t': out += "\\t"; break;
        default: out += c;
        }
    }
    return out + "\"";
}

std::string line_directive(int line, const std::string& file) {
    return "#line " + std::to_string(line < 1 ? 1 : line) + " " + c_string(file) + "\n";
}

std::string pad(int column) { return std::string(column > 1 ? static_cast<std::size_t>(column - 1) : 0, ' '); }

// The default of a parameter, placed at its position in the script so the
// compiler reports mistakes in it there; wrapped so that any C++ default
// (a braced list, NULL, an expression) copy-initializes exactly as it would
// as a default argument.
std::string default_expression(const NativeFunctionSource& f, const NativeParam& p, const std::string& type) {
    std::string out = "[]() -> " + type + " { return\n";
    if (p.default_line > 0)
        out += line_directive(p.default_line, f.file) + pad(p.default_column);
    out += p.default_text + "\n";
    out += line_directive(1, generated_file_name(f.name, "wrapper"));
    out += "; }()";
    return out;
}

// Locals a_0, a_1, ... holding the keyed arguments; returns the call's argument list.
std::string emit_arguments(std::ostringstream& o, const NativeFunctionSource& f, std::size_t first) {
    std::string call;
    for (std::size_t i = first; i < f.params.size(); ++i) {
        const NativeParam& p = f.params[i];
        std::size_t j = i - first;
        std::string a = "strata_args[" + std::to_string(j) + "]";
        std::string var = "a_" + std::to_string(j);
        std::string type = local_type(p.type);
        bool has_default = !trim(p.default_text).empty();
        std::string fallback = has_default ? default_expression(f, p, type) : "";
        NativeArgType kind = native_arg_type(p.type);
        std::string convert;
        switch (kind) {
        case NativeArgType::Number: convert = "strata_script::arg_number<" + base_type(type) + ">(" + a + ")"; break;
        case NativeArgType::Vec3: convert = "strata_script::arg_vec3(" + a + ")"; break;
        case NativeArgType::Material: convert = "strata_script::arg_material(" + a + ")"; break;
        case NativeArgType::String:
            convert = base_type(type) == "char*" ? "strata_script::arg_cstring(" + a + ")"
                                                 : "std::string(strata_script::arg_cstring(" + a + "))";
            break;
        case NativeArgType::MaterialList: convert = "strata_script::arg_material_list(" + a + ")"; break;
        case NativeArgType::MaterialListPtr:
            o << "    List<Material*> " << var << "_items = " << a << ".given ? strata_script::arg_material_list("
              << a << ") : List<Material*>();\n";
            convert = "&" + var + "_items";
            break;
        case NativeArgType::Opaque: convert = ""; break;
        }
        if (convert.empty() && !has_default) {
            o << "    " << type << " " << var << "{};\n";  // never called: the binder refuses such calls
            call += ", " + var;
            continue;
        }
        o << "    " << type << " " << var << " = ";
        if (convert.empty())
            o << fallback;
        else if (has_default)
            o << a << ".given ? " << convert << " : " << fallback;
        else
            o << convert;
        o << ";\n";
        call += ", " + var;
    }
    return call;
}

const char* kCatch =
    "  } catch (const std::exception& strata_e) {\n"
    "    strata_script::copy_message(strata_e.what(), strata_err, strata_errlen);\n"
    "  } catch (...) {\n"
    "    strata_script::copy_message(\"an exception that is not a std::exception\", strata_err, strata_errlen);\n"
    "  }\n"
    "  return 1;\n"
    "}\n";

void emit_entry_points(std::ostringstream& o, const NativeFunctionSource& f, std::size_t index) {
    NativeKind kind = native_kind(f);
    std::size_t first = first_keyed_param(kind);
    o << line_directive(1, generated_file_name(f.name, "wrapper"));
    auto head = [&](const char* what, const std::string& params) {
        o << "extern \"C\" int " << entry_symbol(what, index) << "(const StrataEnv* strata_env, "
          << "const StrataArg* strata_args, " << params << ", char* strata_err, size_t strata_errlen) {\n"
          << "  (void)strata_args;\n"
          << "  strata_script::EnvScope strata_scope(strata_env);\n"
          << "  try {\n";
    };
    const std::string point = "    Vec3f strata_pt(static_cast<float>(strata_p[0]), static_cast<float>(strata_p[1]), "
                              "static_cast<float>(strata_p[2]));\n";
    if (kind == NativeKind::Scalar) {
        head("scalar", "const double* strata_p, double* strata_out");
        std::string args = emit_arguments(o, f, first);
        o << point << "    *strata_out = static_cast<double>(" << f.name << "(strata_pt" << args << "));\n"
          << "    return 0;\n"
          << kCatch;
        head("row", "double strata_x0, double strata_y, double strata_z, double strata_h, size_t strata_n, "
                    "float* strata_out, volatile size_t* strata_cursor");
        args = emit_arguments(o, f, first);
        o << "    const float strata_fy = static_cast<float>(strata_y), strata_fz = static_cast<float>(strata_z);\n"
          << "    for (size_t strata_i = 0; strata_i < strata_n; ++strata_i) {\n"
          << "      *strata_cursor = strata_i;\n"
          << "      Vec3f strata_pt(static_cast<float>(strata_x0 + static_cast<double>(strata_i) * strata_h), "
             "strata_fy, strata_fz);\n"
          << "      strata_out[strata_i] = static_cast<float>(" << f.name << "(strata_pt" << args << "));\n"
          << "    }\n"
          << "    return 0;\n"
          << kCatch;
    } else if (kind == NativeKind::Substance) {
        head("substance", "const double* strata_p, void** strata_out");
        std::string args = emit_arguments(o, f, first);
        o << point << "    Material* strata_m = " << f.name << "(strata_pt" << args << ");\n"
          << "    *strata_out = static_cast<void*>(strata_m);\n"
          << "    return 0;\n"
          << kCatch;
    } else if (kind == NativeKind::Bounds) {
        head("bounds", "double* strata_lo, double* strata_hi");
        std::string args = emit_arguments(o, f, first);
        o << "    Vec3f strata_a, strata_b;\n"
          << "    " << f.name << "(strata_a, strata_b" << args << ");\n"
          << "    for (int strata_k = 0; strata_k < 3; ++strata_k) {\n"
          << "      strata_lo[strata_k] = strata_a[strata_k];\n"
          << "      strata_hi[strata_k] = strata_b[strata_k];\n"
          << "    }\n"
          << "    return 0;\n"
          << kCatch;
    }
}

void emit_registration(std::ostringstream& o, const std::vector<NativeFunctionSource>& functions) {
    o << "#line 1 \"<strata: registration>\"\n";
    for (std::size_t i = 0; i < functions.size(); ++i) {
        const NativeFunctionSource& f = functions[i];
        std::size_t first = first_keyed_param(native_kind(f));
        if (f.params.size() <= first) continue;
        o << "static const StrataParamDecl strata_params_" << i << "[] = {\n";
        for (std::size_t k = first; k < f.params.size(); ++k)
            o << "  {" << c_string(f.params[k].name) << ", " << c_string(trim(f.params[k].type)) << ", "
              << c_string(trim(f.params[k].default_text)) << "},\n";
        o << "};\n";
    }
    o << "extern \"C\" __attribute__((visibility(\"default\"))) const int strata_abi_version = STRATA_ABI_VERSION;\n"
      << "extern \"C\" __attribute__((visibility(\"default\"))) int strata_register(const StrataHost* strata_host, "
         "StrataRegistry* strata_reg) {\n"
      << "  if (!strata_host || strata_host->abi_version != STRATA_ABI_VERSION) return -1;\n";
    for (std::size_t i = 0; i < functions.size(); ++i) {
        const NativeFunctionSource& f = functions[i];
        NativeKind kind = native_kind(f);
        std::size_t first = first_keyed_param(kind);
        std::size_t n = f.params.size() > first ? f.params.size() - first : 0;
        int abi_kind = kind == NativeKind::Substance ? 1 : kind == NativeKind::Scalar ? 2 : kind == NativeKind::Tool ? 3 : 0;
        o << "  {\n    StrataFunctionDecl d = {};\n"
          << "    d.name = " << c_string(f.name) << ";\n"
          << "    d.kind = " << abi_kind << ";\n"
          << "    d.param_count = " << n << ";\n"
          << "    d.params = " << (n ? "strata_params_" + std::to_string(i) : std::string("nullptr")) << ";\n";
        if (kind == NativeKind::Scalar)
            o << "    d.scalar = " << entry_symbol("scalar", i) << ";\n"
              << "    d.scalar_row = " << entry_symbol("row", i) << ";\n";
        if (kind == NativeKind::Substance) o << "    d.substance = " << entry_symbol("substance", i) << ";\n";
        if (kind == NativeKind::Bounds) o << "    d.bounds = " << entry_symbol("bounds", i) << ";\n";
        o << "    if (strata_reg->declare(strata_reg, &d) != 0) return 1;\n  }\n";
    }
    o << "  return 0;\n}\n";
}

}  // namespace

NativeKind native_kind(const NativeFunctionSource& f) {
    std::string raw_ret;
    for (char c : f.return_type)
        if (!std::isspace(static_cast<unsigned char>(c))) raw_ret += c;
    auto param = [&](std::size_t i) { return i < f.params.size() ? base_type(f.params[i].type) : std::string(); };
    auto is_ref = [&](std::size_t i) { return i < f.params.size() && f.params[i].type.find('&') != std::string::npos; };
    bool point = param(0) == "Vec3f";
    if (raw_ret == "Material*" && point) return NativeKind::Substance;
    if ((raw_ret == "float" || raw_ret == "double") && point) return NativeKind::Scalar;
    if (raw_ret == "void") {
        if (param(0) == "Model*") return NativeKind::Tool;
        if (point && param(1) == "Vec3f" && is_ref(0) && is_ref(1) && f.params[0].type.find("const") == std::string::npos &&
            f.params[1].type.find("const") == std::string::npos)
            return NativeKind::Bounds;
    }
    return NativeKind::Other;
}

std::size_t first_keyed_param(NativeKind kind) {
    switch (kind) {
    case NativeKind::Substance:
    case NativeKind::Scalar: return 1;
    case NativeKind::Bounds: return 2;
    case NativeKind::Tool: return 1;
    case NativeKind::Other: return 0;
    }
    return 0;
}

NativeArgType native_arg_type(const std::string& cpp_type) {
    std::string b = base_type(cpp_type);
    if (b == "Vec3f") return NativeArgType::Vec3;
    if (is_number_type(b)) return NativeArgType::Number;
    if (b == "Material*") return NativeArgType::Material;
    if (b == "char*" || b == "std::string" || b == "string") return NativeArgType::String;
    if (b == "List<Material*>") return NativeArgType::MaterialList;
    if (b == "List<Material*>*") return NativeArgType::MaterialListPtr;
    return NativeArgType::Opaque;
}

const char* native_arg_type_name(NativeArgType t) {
    switch (t) {
    case NativeArgType::Number: return "number";
    case NativeArgType::Vec3: return "vec3";
    case NativeArgType::Material: return "material";
    case NativeArgType::String: return "string";
    case NativeArgType::MaterialList: return "list of materials";
    case NativeArgType::MaterialListPtr: return "list of materials";
    case NativeArgType::Opaque: return "opaque";
    }
    return "?";
}

bool needs_tool_api(const NativeFunctionSource& f) {
    static const std::set<std::string> known = {"Vec3f", "Material", "List", "Function", "float", "double",
                                                "int", "long", "short", "unsigned", "signed", "bool", "char",
                                                "void", "const", "std", "string", "size_t"};
    std::vector<std::string> words = identifiers(f.return_type);
    for (const NativeParam& p : f.params)
        for (const std::string& w : identifiers(p.type)) words.push_back(w);
    for (const std::string& w : words)
        if (!known.count(w)) return true;
    return native_kind(f) == NativeKind::Tool;
}

std::string generated_file_name(const std::string& function, const char* part) {
    return std::string("<strata: ") + part + " of " + function + ">";
}

bool parse_generated_file_name(const std::string& path, std::string* function, std::string* part) {
    const std::string head = "<strata: ";
    if (path.rfind(head, 0) != 0 || path.empty() || path.back() != '>') return false;
    std::string body = path.substr(head.size(), path.size() - head.size() - 1);
    std::size_t of = body.find(" of ");
    if (of == std::string::npos) {
        if (part) *part = body;
        if (function) function->clear();
        return true;
    }
    if (part) *part = body.substr(0, of);
    if (function) *function = body.substr(of + 4);
    return true;
}

std::string entry_symbol(const char* what, std::size_t index) {
    return std::string("strata_") + what + "_" + std::to_string(index);
}

std::string generate_translation_unit(const std::vector<NativeFunctionSource>& functions) {
    std::ostringstream o;
    o << "// Generated by strata from the C++ functions of a script. Do not edit:\n"
      << "// it is rebuilt whenever the script changes.\n"
      << "#include <strata/script.h>\n";
    // Prototypes (without defaults, which the definitions give) let a function
    // call one defined further down, as the script's top-level names may.
    for (const NativeFunctionSource& f : functions) {
        o << line_directive(1, generated_file_name(f.name, "prototype"));
        o << trim(f.return_type) << " " << f.name << "(";
        for (std::size_t i = 0; i < f.params.size(); ++i)
            o << (i ? ", " : "") << trim(f.params[i].type) << " " << f.params[i].name;
        o << ");\n";
    }
    for (const NativeFunctionSource& f : functions) {
        o << line_directive(f.line, f.file) << pad(f.column) << f.source << "\n";
    }
    for (std::size_t i = 0; i < functions.size(); ++i) emit_entry_points(o, functions[i], i);
    emit_registration(o, functions);
    return o.str();
}

}  // namespace strata
