// strata/script.h: what the C++ functions written in a .vol script see.
//
//   Material* STRIPED_CHOCOLATE(Vec3f &p) {
//     if (p.y() < 0.2) return Lookup("WHITE_CHOCOLATE");
//     ... }
//   float TRUNK(Vec3f &p) { return sqrt(p.x()*p.x() + p.z()*p.z()) - 0.25; }
//
// `strata run` gathers the script's functions into one translation unit that
// starts with #include <strata/script.h>, compiles it with the system C++
// compiler (-std=c++17) into a shared object and loads it. Documentation:
// docs/script-api.md.
//
// The file has two parts:
//  1. the C ABI between the loaded module and the strata executable
//     (StrataHost, StrataArg, StrataFunctionDecl, ...). The module never links
//     against strata: everything it needs from the host arrives as function
//     pointers, so a module is a plain shared object with no undefined strata
//     symbols. The host includes only this part (STRATA_SCRIPT_ABI_ONLY).
//  2. the point-wise API the script's code uses: Vec3f, Material*, List<T>,
//     Lookup, LookupFloat, noise, turbulence, and <cmath>.
//
// Thread safety: functions are called from many threads at once. Nothing
// here keeps mutable shared state: the host tables Lookup reads are immutable
// while functions run, and the only per-call state is thread-local.

// The strata executable embeds this very file (so a moved binary can still
// write it next to the modules it compiles); see runtime/native_header.cpp.
#if defined(STRATA_EMBED_SCRIPT_HEADER) && !defined(STRATA_SCRIPT_HEADER_EMBEDDED)
#define STRATA_SCRIPT_HEADER_EMBEDDED
__asm__(".pushsection .rodata\n"
        ".globl strata_script_header_text\n"
        "strata_script_header_text:\n"
        ".incbin \"" __FILE__ "\"\n"
        ".byte 0\n"
        ".popsection\n");
#endif

#ifndef STRATA_SCRIPT_H
#define STRATA_SCRIPT_H

#include <stddef.h>

// ---------------------------------------------------------------------------
// 1. The module ABI. Bump STRATA_ABI_VERSION whenever anything below changes:
//    a cached module built against another version is recompiled.
#define STRATA_ABI_VERSION 1

extern "C" {

struct StrataHost;

// What a call runs against: the host's function table and its context (the
// run's material and number tables). Passed to every entry point, so one
// loaded module can serve several runs (tests) without global state.
typedef struct StrataEnv {
    const struct StrataHost* host;
    const void* ctx;
} StrataEnv;

// One argument of a call `F { key = value ... }`, in declaration order.
// given == 0: the key was left out and the wrapper uses the C++ default.
typedef struct StrataArg {
    int given;
    int count;             // list length (items) / 3 for a vec3
    double num[3];         // a number in num[0]; a vec3 in num[0..2]
    const char* str;       // a string
    void* ptr;             // a Material* (null: nothing)
    void* const* items;    // a list of Material*
} StrataArg;

// Entry points generated per function. They return 0, or 1 with a message in
// err (an exception escaped the function: its what()).
typedef int (*StrataScalarFn)(const StrataEnv* env, const StrataArg* args, const double* p, double* out, char* err,
                              size_t errlen);
// Values at x0 + i*h (i < n) along one grid row at (y, z). *cursor is kept at
// the index being evaluated, so a fault can be reported with its point.
typedef int (*StrataScalarRowFn)(const StrataEnv* env, const StrataArg* args, double x0, double y, double z,
                                 double h, size_t n, float* out, volatile size_t* cursor, char* err, size_t errlen);
typedef int (*StrataSubstanceFn)(const StrataEnv* env, const StrataArg* args, const double* p, void** out,
                                 char* err, size_t errlen);

// A companion `void F_bounds(Vec3f &lo, Vec3f &hi, ...)`: the box of F's inside.
typedef int (*StrataBoundsFn)(const StrataEnv* env, const StrataArg* args, double* lo, double* hi, char* err,
                              size_t errlen);

enum StrataKind { STRATA_OTHER = 0, STRATA_SUBSTANCE = 1, STRATA_SCALAR = 2, STRATA_TOOL = 3 };

typedef struct StrataParamDecl {
    const char* name;
    const char* type;          // as written: "float", "Vec3f &", "List<Material*> *"
    const char* default_text;  // C++ text, "" when none
} StrataParamDecl;

typedef struct StrataFunctionDecl {
    const char* name;
    int kind;                        // StrataKind
    int param_count;                 // parameters bound by key (the point excluded)
    const StrataParamDecl* params;
    StrataScalarFn scalar;           // STRATA_SCALAR
    StrataScalarRowFn scalar_row;    // STRATA_SCALAR
    StrataSubstanceFn substance;     // STRATA_SUBSTANCE
    StrataBoundsFn bounds;           // a `void NAME(Vec3f &lo, Vec3f &hi, ...)` function
} StrataFunctionDecl;

typedef struct StrataRegistry {
    void* self;
    int (*declare)(struct StrataRegistry* reg, const StrataFunctionDecl* decl);  // 0 ok
} StrataRegistry;

// The host's services. On failure a lookup returns null / nonzero and writes
// a message to err.
typedef struct StrataHost {
    int abi_version;
    void* (*lookup_material)(const void* ctx, const char* name, char* err, size_t errlen);
    int (*lookup_number)(const void* ctx, const char* name, double* out, char* err, size_t errlen);
    void* (*lookup_function)(const void* ctx, const char* name, char* err, size_t errlen);
    double (*noise)(double x, double y, double z);
    double (*turbulence)(double x, double y, double z, int octaves);
} StrataHost;

// Exported by every module: its ABI version, and the registration function,
// which checks host->abi_version and declares each function.
typedef int (*StrataRegisterFn)(const StrataHost* host, StrataRegistry* reg);
#define STRATA_REGISTER_SYMBOL "strata_register"
#define STRATA_ABI_SYMBOL "strata_abi_version"

}  // extern "C"

#ifndef STRATA_SCRIPT_ABI_ONLY
// ---------------------------------------------------------------------------
// 2. The point-wise API.
#include <math.h>
#include <stdlib.h>

#include <cmath>
#include <cstring>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

// A point or direction (single precision, as in the paper).
class Vec3f {
public:
    Vec3f() : v_{0.0f, 0.0f, 0.0f} {}
    Vec3f(float x, float y, float z) : v_{x, y, z} {}

    float x() const { return v_[0]; }
    float y() const { return v_[1]; }
    float z() const { return v_[2]; }
    float& operator[](int i) { return v_[i]; }
    float operator[](int i) const { return v_[i]; }
    void set(float x, float y, float z) { v_[0] = x; v_[1] = y; v_[2] = z; }

    Vec3f operator+(const Vec3f& o) const { return Vec3f(v_[0] + o.v_[0], v_[1] + o.v_[1], v_[2] + o.v_[2]); }
    Vec3f operator-(const Vec3f& o) const { return Vec3f(v_[0] - o.v_[0], v_[1] - o.v_[1], v_[2] - o.v_[2]); }
    Vec3f operator-() const { return Vec3f(-v_[0], -v_[1], -v_[2]); }
    Vec3f operator*(float s) const { return Vec3f(v_[0] * s, v_[1] * s, v_[2] * s); }
    Vec3f operator/(float s) const { return Vec3f(v_[0] / s, v_[1] / s, v_[2] / s); }
    Vec3f& operator+=(const Vec3f& o) { v_[0] += o.v_[0]; v_[1] += o.v_[1]; v_[2] += o.v_[2]; return *this; }
    Vec3f& operator-=(const Vec3f& o) { v_[0] -= o.v_[0]; v_[1] -= o.v_[1]; v_[2] -= o.v_[2]; return *this; }
    Vec3f& operator*=(float s) { v_[0] *= s; v_[1] *= s; v_[2] *= s; return *this; }
    Vec3f& operator/=(float s) { v_[0] /= s; v_[1] /= s; v_[2] /= s; return *this; }
    bool operator==(const Vec3f& o) const { return v_[0] == o.v_[0] && v_[1] == o.v_[1] && v_[2] == o.v_[2]; }
    bool operator!=(const Vec3f& o) const { return !(*this == o); }

    float dot(const Vec3f& o) const { return v_[0] * o.v_[0] + v_[1] * o.v_[1] + v_[2] * o.v_[2]; }
    Vec3f cross(const Vec3f& o) const {
        return Vec3f(v_[1] * o.v_[2] - v_[2] * o.v_[1], v_[2] * o.v_[0] - v_[0] * o.v_[2],
                     v_[0] * o.v_[1] - v_[1] * o.v_[0]);
    }
    float length() const { return std::sqrt(dot(*this)); }
    // Scales to unit length in place (a zero vector stays zero); returns *this.
    Vec3f& normalize() {
        float l = length();
        if (l > 0.0f) *this /= l;
        return *this;
    }

private:
    float v_[3];
};
inline Vec3f operator*(float s, const Vec3f& v) { return v * s; }
inline float dot(const Vec3f& a, const Vec3f& b) { return a.dot(b); }
inline Vec3f cross(const Vec3f& a, const Vec3f& b) { return a.cross(b); }
inline float length(const Vec3f& v) { return v.length(); }
// A unit-length copy (zero stays zero).
inline Vec3f normalize(const Vec3f& v) {
    Vec3f u = v;
    return u.normalize();
}

// A material of the script (opaque: compare, pass around, return). nullptr is
// `nothing` (air).
struct Material;
// A C++ function of the script, as Lookup("NAME") returns it (for the tool
// API: particle motion and action functions).
struct Function;

// A list, as the paper's tools use it: numElements() / getElement(i).
template <class T>
class List {
public:
    List() = default;
    explicit List(T single) : items_{single} {}
    List(std::initializer_list<T> items) : items_(items) {}
    int numElements() const { return static_cast<int>(items_.size()); }
    // Throws (reported with the function's name) when i is out of range.
    T getElement(int i) const {
        if (i < 0 || i >= numElements())
            throw std::out_of_range("List::getElement(" + std::to_string(i) + ") of a list of " +
                                    std::to_string(numElements()) + " elements");
        return items_[static_cast<size_t>(i)];
    }
    void addElement(T item) { items_.push_back(item); }
    bool contains(const T& item) const {
        for (const T& x : items_)
            if (x == item) return true;
        return false;
    }
    void clear() { items_.clear(); }
    typename std::vector<T>::const_iterator begin() const { return items_.begin(); }
    typename std::vector<T>::const_iterator end() const { return items_.end(); }

private:
    std::vector<T> items_;
};

namespace strata_script {

// An error raised by the API (unknown name, ...): it reaches the host as the
// call's error message, like any exception the function throws.
class ScriptError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The environment of the call running on this thread (set by the generated
// wrapper around every call).
inline thread_local const StrataEnv* current_env = nullptr;

class EnvScope {
public:
    explicit EnvScope(const StrataEnv* env) : previous_(current_env) { current_env = env; }
    ~EnvScope() { current_env = previous_; }
    EnvScope(const EnvScope&) = delete;
    EnvScope& operator=(const EnvScope&) = delete;

private:
    const StrataEnv* previous_;
};

inline const StrataEnv& env() {
    if (!current_env) throw ScriptError("the strata API was used outside a call from strata");
    return *current_env;
}

// Lookup("NAME"): converts to the script value's type at the use.
class LookupResult {
public:
    explicit LookupResult(const char* name) : name_(name) {}
    operator Material*() const {
        char err[256] = "";
        void* m = env().host->lookup_material(env().ctx, name_, err, sizeof err);
        if (!m && err[0]) throw ScriptError(err);
        return static_cast<Material*>(m);
    }
    operator Function*() const {
        char err[256] = "";
        void* f = env().host->lookup_function(env().ctx, name_, err, sizeof err);
        if (!f) throw ScriptError(err);
        return static_cast<Function*>(f);
    }

private:
    const char* name_;
};

// Argument conversion used by the generated wrappers.
template <class T>
inline T arg_number(const StrataArg& a) { return static_cast<T>(a.num[0]); }
inline Vec3f arg_vec3(const StrataArg& a) {
    return Vec3f(static_cast<float>(a.num[0]), static_cast<float>(a.num[1]), static_cast<float>(a.num[2]));
}
inline Material* arg_material(const StrataArg& a) { return static_cast<Material*>(a.ptr); }
inline const char* arg_cstring(const StrataArg& a) { return a.str ? a.str : ""; }
inline List<Material*> arg_material_list(const StrataArg& a) {
    List<Material*> l;
    for (int i = 0; i < a.count; ++i) l.addElement(static_cast<Material*>(a.items[i]));
    return l;
}
inline void copy_message(const char* what, char* err, size_t errlen) {
    if (!err || errlen == 0) return;
    std::strncpy(err, what ? what : "", errlen - 1);
    err[errlen - 1] = '\0';
}

}  // namespace strata_script

// The script's material (or C++ function, for Function*) called NAME.
inline strata_script::LookupResult Lookup(const char* name) { return strata_script::LookupResult(name); }
inline strata_script::LookupResult Lookup(const std::string& name) { return strata_script::LookupResult(name.c_str()); }

// The script's number called NAME (a top-level assignment, after -D).
inline float LookupFloat(const char* name) {
    const StrataEnv& e = strata_script::env();
    char err[256] = "";
    double x = 0.0;
    if (e.host->lookup_number(e.ctx, name, &x, err, sizeof err) != 0) throw strata_script::ScriptError(err);
    return static_cast<float>(x);
}
inline float LookupFloat(const std::string& name) { return LookupFloat(name.c_str()); }

// Perlin gradient noise in about [-1, 1] (0 at integer lattice points), and
// turbulence: sum over octaves i of |noise(2^i p)| / 2^i. The same functions
// as the `noise` and `turbulence` built-ins use (seed 0).
inline float noise(const Vec3f& p) {
    return static_cast<float>(strata_script::env().host->noise(p.x(), p.y(), p.z()));
}
inline float turbulence(const Vec3f& p, int octaves) {
    return static_cast<float>(strata_script::env().host->turbulence(p.x(), p.y(), p.z(), octaves));
}

#endif  // STRATA_SCRIPT_ABI_ONLY
#endif  // STRATA_SCRIPT_H
