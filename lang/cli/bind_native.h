// Binding of the script's C++ functions (paper §2.2): a use such as
// `velocity = BUMPY`, `material = STRIPED_CHOCOLATE` or
// `distance_field = TRUNK { radius = 0.3 }` becomes a runtime Field or a
// procedural Substance that calls the compiled function.
//
// The module (runtime/native_module.h) is built on first use, from every
// C++ function of the program that the point-wise API can compile (tools
// wait for the tool API); a compile error is reported at script positions
// (lang/cli/compiler_diagnostics.h).
//
// Arguments: the evaluator has checked the keys; a parameter given in the
// call (its DValue has a valid range) is passed, one left out takes its C++
// default, evaluated in C++ by the generated wrapper. Numbers, vec3s,
// strings, materials (Material*), `nothing` (nullptr) and lists of materials
// can be passed.
//
// Errors: BindError. Compile errors: diagnostics are reported into `diags`
// first, then BindError with an EMPTY message and code 65 is thrown (the
// caller must not report it again). --no-native: BindError 65 at the first
// use, naming the function. A crash or exception inside a function while the
// model is built arrives as strata::NativeCallError (a RuntimeError, kind
// Internal: exit 70); located() turns it into a BindError at the function.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "lang/cli/bind_support.h"
#include "lang/cli/realize.h"
#include "lang/description.h"
#include "lang/diagnostics.h"
#include "runtime/field.h"
#include "runtime/native_call.h"
#include "runtime/native_module.h"
#include "runtime/scene.h"

namespace strata::cli {

class NativeBinder {
public:
    // The run's id of a material node (the binding layer's material table).
    using MaterialOf = std::function<MaterialId(const lang::NodePtr& material)>;

    NativeBinder(const lang::Program& program, const RunOptions& options, lang::DiagnosticEngine& diags,
                 MaterialOf material_of, NativeBuildOptions build = {});

    // True if `v` is a script C++ function: a CppFunctionRef, or a Node
    // calling one (`F { k = v }`).
    bool is_native(const lang::DValue& v) const;
    // A distance field or velocity: `float F(Vec3f &p, ...)`.
    FieldPtr scalar_field(const lang::DValue& v);
    // A procedural substance: `Material* F(Vec3f &p, ...)`.
    Substance substance(const lang::DValue& v);
    // The bound call itself (tests, benches).
    std::shared_ptr<const NativeCall> call(const lang::DValue& v, NativeKind expected);

    BindError located(const NativeCallError& e) const;
    // The same without a binder (after the run's objects are gone): exit 70,
    // at the function's name in `program`.
    static BindError located(const lang::Program& program, const NativeCallError& e);

    // The loaded module (nullptr before the first use).
    const NativeModule* module() const { return module_.get(); }

private:
    struct Use {
        std::string name;
        const lang::Node* node = nullptr;  // null: used by name, all defaults
        lang::SourceRange range;
    };
    Use use_of(const lang::DValue& v) const;
    void ensure_module(const Use& use);
    void fill_environment();
    NativeArgValue convert(const NativeFunction& fn, const NativeParam& p, const lang::DValue& v, const Use& use);
    lang::SourceRange name_range(const std::string& function) const;

    const lang::Program& program_;
    RunOptions options_;
    lang::DiagnosticEngine& diags_;
    MaterialOf material_of_;
    NativeBuildOptions build_;
    std::map<std::string, lang::SourceRange> names_;  // C++ function -> its name in the script
    std::shared_ptr<const NativeModule> module_;
    std::shared_ptr<NativeEnvironment> env_;
};

}  // namespace strata::cli
