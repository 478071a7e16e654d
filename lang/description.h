// The evaluator's output: a typed description of what the script asks for.
// It is a DAG of nodes, each a call of a built-in (or of a script C++
// function) with every parameter bound to a typed value, defaults applied.
// The description knows no geometry: the CLI's binding layer (lang/cli/realize)
// turns it into runtime objects, keyed by built-in name.
#pragma once
#include <array>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "lang/source.h"

namespace strata::lang {

// The language's types (Appendix A of the paper, plus a few of our own).
enum class Type {
    Integer, Float, String, Vec3, List,
    Material, Substance, Thickness, Velocity,
    Layer, Layers, DistanceField, Volume, Function, Model,
    Nothing, Fill, Any,
};
const char* type_name(Type t);

struct Node;
using NodePtr = std::shared_ptr<const Node>;

// A C++ function defined in the script, as the evaluator sees it.
struct CppFunctionRef {
    std::string name;
    std::string signature;  // e.g. "Material* (Vec3f &p)"
    SourceRange range;
};

struct DValue;
using DList = std::vector<DValue>;

struct DValue {
    Type type = Type::Nothing;
    // Integer -> long long; Float/Thickness number -> double; String/Path -> string;
    // Vec3 -> array; List/Layers -> DList; node-valued types -> NodePtr;
    // function-valued (C++) -> CppFunctionRef; Fill/Nothing -> monostate.
    std::variant<std::monostate, long long, double, std::string, std::array<double, 3>, DList, NodePtr,
                 CppFunctionRef>
        data;
    SourceRange range;  // where the value was written (or the default's declaration)

    bool is_number() const { return std::holds_alternative<double>(data) || std::holds_alternative<long long>(data); }
    double as_number() const {
        if (auto* i = std::get_if<long long>(&data)) return static_cast<double>(*i);
        return std::get<double>(data);
    }
};

// One call of a built-in (material, volume, surface_mesh, sphere, ...).
struct Node {
    std::string builtin;                 // declared name in the built-in table
    Type type = Type::Any;               // result type
    std::map<std::string, DValue> args;  // every declared parameter present (defaults applied), unless optional-without-default
    std::string assigned_name;           // "CHOCOLATE" when written as CHOCOLATE = material {...}
    SourceRange range;

    const DValue* arg(const std::string& key) const {
        auto it = args.find(key);
        return it == args.end() ? nullptr : &it->second;
    }
};

// A top-level operation (tool call): HAMMER { model = ... }, save { ... }.
struct Operation {
    std::string tool;
    std::map<std::string, DValue> args;
    SourceRange range;
    bool user_defined = false;  // the script defines this tool in C++
};

struct Program {
    // Top-level assignments in source order, after -D overrides.
    std::vector<std::pair<std::string, DValue>> globals;
    // Every material reachable from the program, in first-definition order.
    std::vector<NodePtr> materials;
    std::vector<Operation> operations;
    std::vector<CppFunctionRef> cpp_functions;
    const DValue* global(const std::string& name) const {
        for (auto& [n, v] : globals)
            if (n == name) return &v;
        return nullptr;
    }
};

}  // namespace strata::lang
