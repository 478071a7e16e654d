#include "lang/cpp_signature.h"


namespace strata::lang {
namespace {

// "const Vec3f &" -> "Vec3f&": spaces and const do not change the role.
std::string normalize(std::string t) {
    std::string out;
    for (char c : t)
        if (c != ' ' && c != '\t' && c != '\n' && c != '\r') out += c;
    if (out.rfind("const", 0) == 0) out = out.substr(5);
    return out;
}

std::string trim(const std::string& s) {
    std::size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

}  // namespace

Type cpp_type(const std::string& cpp, Type* element) {
    std::string t = normalize(cpp);
    if (element) *element = Type::Any;
    if (t == "Model*" || t == "Model&") return Type::Model;
    if (t == "Vec3f" || t == "Vec3f&") return Type::Vec3;
    if (t == "float" || t == "double") return Type::Float;
    if (t == "int" || t == "long" || t == "unsigned" || t == "unsignedint" || t == "size_t" || t == "bool")
        return Type::Integer;
    if (t == "Material*") return Type::Material;
    if (t == "Volume*") return Type::Volume;
    if (t == "char*" || t == "std::string" || t == "std::string&" || t == "string") return Type::String;
    if (t.rfind("List<Material*>", 0) == 0) {
        if (element) *element = Type::Material;
        return Type::List;
    }
    return Type::Any;
}

CppSignature analyze_cpp_function(const CppFunction& f) {
    CppSignature s;
    std::string ret = normalize(f.return_type);
    std::string first = f.params.empty() ? "" : normalize(f.params[0].type);
    bool point = first == "Vec3f&" || first == "Vec3f";
    if (ret == "Material*" && point)
        s.kind = CppKind::Substance;
    else if ((ret == "float" || ret == "double") && point)
        s.kind = CppKind::Scalar;
    else if (ret == "void" && (first == "Model*" || first == "Model&"))
        s.kind = CppKind::Tool;

    std::string params;
    for (std::size_t i = 0; i < f.params.size(); ++i) {
        const CppParam& p = f.params[i];
        std::string type = trim(p.type);
        char last = type.empty() ? ' ' : type.back();
        std::string one = type + (last == '*' || last == '&' ? "" : " ") + p.name;
        if (!p.default_text.empty()) one += " = " + p.default_text;
        params += (i ? ", " : "") + one;
        bool implicit_point = i == 0 && (s.kind == CppKind::Substance || s.kind == CppKind::Scalar);
        if (implicit_point) continue;
        CppParamInfo info;
        info.name = p.name;
        info.type = cpp_type(p.type, &info.element);
        info.default_text = p.default_text;
        info.range = p.range;
        s.params.push_back(info);
    }
    s.ref.name = f.name;
    s.ref.signature = trim(f.return_type) + " (" + params + ")";
    s.ref.range = f.range;
    s.text = trim(f.return_type) + " " + f.name + "(" + params + ")";
    return s;
}

DValue cpp_default_value(const CppParamInfo& p) {
    // Kept as C++ text, unevaluated: the default belongs to the C++ function
    // and means whatever the C++ compiler makes of it.
    DValue v;
    v.type = Type::Any;
    v.data = trim(p.default_text);
    return v;
}

}  // namespace strata::lang
