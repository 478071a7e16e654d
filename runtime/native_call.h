// A script C++ function with its arguments bound, and the runtime objects
// made from it: a Field (distance field or velocity) or a procedural
// Substance. Every call runs under the fault guard (runtime/native_guard.h);
// a crash or an exception escaping the function becomes a NativeCallError
// naming the function, where it is defined, and the point.
//
// Bounds of a native field: a script function has no known extent, so
// bounds() is Box::infinite() (sampling clips it to the scene's box), unless
// the script also defines `void NAME_bounds(Vec3f &lo, Vec3f &hi, ...)`:
// then that box, computed with the same keyed arguments (matched by name).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "runtime/field.h"
#include "runtime/native_host.h"
#include "runtime/scene.h"

namespace strata {

class NativeCallError : public RuntimeError {
public:
    NativeCallError(const NativeFunction& f, const std::string& problem);
    const std::string& function() const { return function_; }
    const std::string& file() const { return file_; }
    int line() const { return line_; }
    int column() const { return column_; }
    const std::string& problem() const { return problem_; }  // the message without the location

private:
    std::string function_, file_, problem_;
    int line_ = 0, column_ = 0;
};

// One argument as the binder converts it (see StrataArg).
struct NativeArgValue {
    bool given = false;
    double num[3] = {0, 0, 0};
    std::string str;
    void* material = nullptr;
    std::vector<void*> materials;
};

class NativeCall {
public:
    // `args` in the order of fn.params.
    NativeCall(std::shared_ptr<const NativeModule> module, const NativeFunction& fn,
               std::shared_ptr<const NativeEnvironment> env, std::vector<NativeArgValue> args);
    NativeCall(const NativeCall&) = delete;
    NativeCall& operator=(const NativeCall&) = delete;

    const NativeFunction& function() const { return *fn_; }
    double scalar(const Vec3& p) const;
    // out[i] = value at (x0 + i*h, y, z), i < n.
    void scalar_row(double x0, double y, double z, double h, std::size_t n, float* out) const;
    MaterialId substance(const Vec3& p) const;
    // The companion NAME_bounds box, or Box::infinite().
    Box bounds() const;

private:
    std::shared_ptr<const NativeModule> module_;
    const NativeFunction* fn_;
    std::shared_ptr<const NativeEnvironment> env_holder_;
    StrataEnv env_;
    std::vector<NativeArgValue> values_;
    std::vector<StrataArg> args_;
    std::vector<StrataArg> bounds_args_;
};

FieldPtr make_native_field(std::shared_ptr<const NativeCall> call);
Substance make_native_substance(std::shared_ptr<const NativeCall> call);

}  // namespace strata
