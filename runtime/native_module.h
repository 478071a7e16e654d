// A script's C++ functions, compiled and loaded: one translation unit
// (runtime/native_codegen.h) compiled by the system compiler into a shared
// object, cached, dlopen'ed, and its functions registered with the host.
//
// Compiler: $STRATA_CXX (may hold extra words: "ccache c++") or `c++`, run
// with -std=c++17 -O2 -shared -fPIC and the include directory of
// strata/script.h (the text embedded in the executable, written into the
// cache, so a moved binary still works).
//
// Cache: $XDG_CACHE_HOME/strata (default ~/.cache/strata), native/<key>.so,
// where key hashes the generated source, the header text, the compiler's
// identity (resolved path, size, modification time: no process is started on
// a cache hit), the flags and the ABI version. A cached module whose ABI
// version or registered functions do not match is rebuilt. Objects are
// written to a temporary name and renamed, so concurrent runs are safe.
#pragma once
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#define STRATA_SCRIPT_ABI_ONLY
#include "runtime/include/strata/script.h"
#undef STRATA_SCRIPT_ABI_ONLY

#include "runtime/errors.h"
#include "runtime/native_codegen.h"

namespace strata {

struct NativeBuildOptions {
    std::string compiler;   // "" -> $STRATA_CXX, else "c++"
    std::string cache_dir;  // "" -> $XDG_CACHE_HOME/strata or $HOME/.cache/strata
    std::vector<std::string> extra_flags;
    std::function<void(const std::string&)> log;  // progress lines ("using cached native module ...")
};

// The compiler rejected the generated source. output() is what it printed
// (in script coordinates thanks to #line); lang/cli/compiler_diagnostics
// turns it into located diagnostics.
class NativeCompileError : public RuntimeError {
public:
    NativeCompileError(const std::string& message, std::string output, std::string source_path)
        : RuntimeError(ErrorKind::BadInput, message), output_(std::move(output)), source_path_(std::move(source_path)) {}
    const std::string& output() const { return output_; }
    const std::string& source_path() const { return source_path_; }  // the generated .cpp

private:
    std::string output_;
    std::string source_path_;
};

class NativeModule;

// One loaded function.
struct NativeFunction {
    std::string name;
    NativeKind kind = NativeKind::Other;
    std::vector<NativeParam> params;  // bound by key, in order (the point excluded)
    std::string file;                 // where it is defined
    int line = 0, column = 0;
    StrataScalarFn scalar = nullptr;
    StrataScalarRowFn scalar_row = nullptr;
    StrataSubstanceFn substance = nullptr;
    StrataBoundsFn bounds_fn = nullptr;
    const NativeFunction* bounds = nullptr;  // the companion NAME_bounds, if defined
    const NativeModule* module = nullptr;
};

class NativeModule {
public:
    // Compiles (or finds in the cache) and loads `functions`. Functions that
    // need the tool API are left out (excluded()). Throws NativeCompileError
    // when the compiler rejects the code, RuntimeError when it cannot be run
    // or the module cannot be loaded.
    static std::shared_ptr<NativeModule> build(const std::vector<NativeFunctionSource>& functions,
                                               const NativeBuildOptions& options = {});
    ~NativeModule();
    NativeModule(const NativeModule&) = delete;
    NativeModule& operator=(const NativeModule&) = delete;

    const NativeFunction* find(const std::string& name) const;
    const std::vector<NativeFunction>& functions() const { return functions_; }
    const std::vector<std::string>& excluded() const { return excluded_; }

    bool from_cache() const { return from_cache_; }
    const std::string& object_path() const { return object_path_; }
    const std::string& source_path() const { return source_path_; }
    double compile_seconds() const { return compile_seconds_; }

    // Set after a call crashed: the abandoned frames may have left the
    // module's state broken, so later calls fail at once.
    // The first crash is kept: every later call reports that same one, so the
    // error a run prints does not depend on which thread lost the race.
    void mark_crashed(const NativeFunction* function, const std::string& problem) const {
        std::lock_guard<std::mutex> lock(crash_mutex_);
        if (!crashed_.load(std::memory_order_relaxed)) {
            crash_function_ = function;
            crash_problem_ = problem;
            crashed_.store(true, std::memory_order_release);
        }
    }
    bool crashed() const { return crashed_.load(std::memory_order_acquire); }
    std::pair<const NativeFunction*, std::string> first_crash() const {
        std::lock_guard<std::mutex> lock(crash_mutex_);
        return {crash_function_, crash_problem_};
    }

    // The key a set of functions would be cached under (for tests).
    static std::string cache_key(const std::vector<NativeFunctionSource>& functions,
                                 const NativeBuildOptions& options = {});
    // The cache directory `options` resolves to.
    static std::string cache_directory(const NativeBuildOptions& options = {});

private:
    NativeModule() = default;
    bool load(const std::string& path, const std::vector<NativeFunctionSource>& expected, std::string* why);

    void* handle_ = nullptr;
    std::vector<NativeFunction> functions_;
    std::map<std::string, std::size_t> by_name_;
    std::vector<std::string> excluded_;
    bool from_cache_ = false;
    std::string object_path_;
    std::string source_path_;
    double compile_seconds_ = 0;
    mutable std::atomic<bool> crashed_{false};
    mutable std::mutex crash_mutex_;
    mutable const NativeFunction* crash_function_ = nullptr;
    mutable std::string crash_problem_;
};

// The host's function table (runtime/native_host.cpp).
const StrataHost* native_host();

}  // namespace strata
