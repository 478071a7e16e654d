// The translation unit strata compiles from a script's C++ functions.
//
//   #include <strata/script.h>
//   <prototypes of every function, without defaults>   (so order does not matter)
//   #line 33 "striped_candy.vol"
//   Material* STRIPED_CHOCOLATE(Vec3f &p) { ... }     (padded to its column)
//   <per function: extern "C" entry points taking the point and the argument
//    array; a left-out argument takes its C++ default, evaluated in C++ and
//    itself placed under #line at the default's position in the script>
//   extern "C" int strata_register(const StrataHost*, StrataRegistry*)
//
// Every block sits under a #line directive and is indented to its column, so
// the compiler reports errors at script positions. Generated code sits under
// pseudo file names (generated_file_name()) that the diagnostics mapping
// recognises. The runtime knows no syntax: the lang side fills
// NativeFunctionSource from the script (lang/cli/bind_native.cpp).
#pragma once
#include <string>
#include <vector>

namespace strata {

struct NativeParam {
    std::string type;          // as written: "Vec3f &", "float", "List<Material*> *"
    std::string name;
    std::string default_text;  // C++ expression, "" when none
    int default_line = 0;      // where default_text starts in the script (0: unknown)
    int default_column = 0;
};

struct NativeFunctionSource {
    std::string name;
    std::string return_type;
    std::vector<NativeParam> params;  // every parameter, the point included
    std::string file;                 // script path, as diagnostics name it
    int line = 1, column = 1;         // where `source` starts
    std::string source;               // the definition, signature through the final '}'
};

// What a function is, from its signature (same rules as lang/cpp_signature.h).
enum class NativeKind {
    Substance,  // Material* F(Vec3f &p, ...)
    Scalar,     // float/double F(Vec3f &p, ...)
    Bounds,     // void F(Vec3f &lo, Vec3f &hi, ...): a box, for a companion F_bounds
    Tool,       // void F(Model *model, ...)
    Other,      // helpers: callable from other functions only
};
NativeKind native_kind(const NativeFunctionSource& f);
// Parameters bound by key: all but the point (Substance, Scalar) or lo/hi (Bounds).
std::size_t first_keyed_param(NativeKind kind);

// How an argument value reaches a parameter.
enum class NativeArgType { Number, Vec3, Material, String, MaterialList, MaterialListPtr, Opaque };
NativeArgType native_arg_type(const std::string& cpp_type);
const char* native_arg_type_name(NativeArgType t);

// True if the signature uses types the point-wise API does not have (Model,
// Particle, Tetra, ...): such functions wait for the tool API and are left
// out of the module.
bool needs_tool_api(const NativeFunctionSource& f);

// Pseudo file names of generated code in compiler messages.
std::string generated_file_name(const std::string& function, const char* part);  // part: "prototype", "wrapper"
// The function a pseudo file name belongs to, and its part; false if `path` is not one.
bool parse_generated_file_name(const std::string& path, std::string* function, std::string* part);

// Symbol names of a function's entry points (index = position in `functions`).
std::string entry_symbol(const char* what, std::size_t index);

// The whole translation unit for `functions` (none may need the tool API).
std::string generate_translation_unit(const std::vector<NativeFunctionSource>& functions);

}  // namespace strata
