#include "runtime/native_call.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <cstdio>

#include "runtime/native_guard.h"

namespace strata {
namespace {

std::string point_text(double x, double y, double z) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "(%.6g, %.6g, %.6g)", x, y, z);
    return buf;
}

template <class F>
void trampoline(void* data) {
    (*static_cast<F*>(data))();
}

// Runs body() under the fault guard; body must not throw (it would leave the
// guard armed), so failures are returned as text.
template <class F>
int guarded(F& body) {
    return run_guarded(&trampoline<F>, &body);
}

StrataArg to_abi(const NativeArgValue& v) {
    StrataArg a = {};
    a.given = v.given ? 1 : 0;
    a.num[0] = v.num[0];
    a.num[1] = v.num[1];
    a.num[2] = v.num[2];
    a.str = v.str.c_str();
    a.ptr = v.material;
    a.count = static_cast<int>(v.materials.size());
    a.items = v.materials.empty() ? nullptr : v.materials.data();
    return a;
}

class NativeField final : public Field {
public:
    explicit NativeField(std::shared_ptr<const NativeCall> call) : call_(std::move(call)), bounds_(call_->bounds()) {}
    double eval(const Vec3& p) const override { return call_->scalar(p); }
    Box bounds() const override { return bounds_; }
    // Whole rows per call: one guard and one indirect call per row, and the
    // function inlined into the generated row loop.
    void sample(const Grid& grid, double, std::vector<float>& out) const override {
        out.resize(grid.size());
        tbb::parallel_for(tbb::blocked_range2d<int>(0, grid.nz, 0, grid.ny), [&](const tbb::blocked_range2d<int>& r) {
            for (int k = r.rows().begin(); k < r.rows().end(); ++k)
                for (int j = r.cols().begin(); j < r.cols().end(); ++j)
                    call_->scalar_row(grid.origin.x, grid.origin.y + j * grid.h, grid.origin.z + k * grid.h, grid.h,
                                      static_cast<std::size_t>(grid.nx), &out[grid.index(0, j, k)]);
        });
    }

private:
    std::shared_ptr<const NativeCall> call_;
    Box bounds_;
};

}  // namespace

NativeCallError::NativeCallError(const NativeFunction& f, const std::string& problem)
    : RuntimeError(ErrorKind::Internal, "C++ function '" + f.name + "' " + problem + " (defined at " + f.file + ":" +
                                            std::to_string(f.line) + ":" + std::to_string(f.column) + ")"),
      function_(f.name),
      file_(f.file),
      problem_(problem),
      line_(f.line),
      column_(f.column) {}

namespace {
// After any crash every call fails with the first crash's error.
[[noreturn]] void throw_first_crash(const NativeModule& module) {
    auto [function, problem] = module.first_crash();
    throw NativeCallError(*function, problem);
}
[[noreturn]] void throw_crash(const NativeModule& module, const NativeFunction& fn, const std::string& problem) {
    module.mark_crashed(&fn, problem);
    throw_first_crash(module);
}
}  // namespace

NativeCall::NativeCall(std::shared_ptr<const NativeModule> module, const NativeFunction& fn,
                       std::shared_ptr<const NativeEnvironment> env, std::vector<NativeArgValue> args)
    : module_(std::move(module)), fn_(&fn), env_holder_(std::move(env)), values_(std::move(args)) {
    if (values_.size() != fn.params.size())
        throw RuntimeError(ErrorKind::Internal, "C++ function '" + fn.name + "' takes " +
                                                    std::to_string(fn.params.size()) + " keyed arguments, " +
                                                    std::to_string(values_.size()) + " were bound");
    env_ = env_holder_->env();
    for (const NativeArgValue& v : values_) args_.push_back(to_abi(v));
    if (fn.bounds) {
        for (const NativeParam& bp : fn.bounds->params) {
            StrataArg a = {};
            for (std::size_t i = 0; i < fn.params.size(); ++i)
                if (fn.params[i].name == bp.name) a = args_[i];
            bounds_args_.push_back(a);
        }
    }
}

double NativeCall::scalar(const Vec3& p) const {
    if (module_->crashed()) throw_first_crash(*module_);
    double xyz[3] = {p.x, p.y, p.z};
    double value = 0;
    char err[512];
    err[0] = '\0';
    int rc = 0;
    auto body = [&] { rc = fn_->scalar(&env_, args_.data(), xyz, &value, err, sizeof err); };
    if (int sig = guarded(body)) {
        throw_crash(*module_, *fn_, std::string("crashed: ") + fault_description(sig) + " at p = " +
                                        point_text(p.x, p.y, p.z));
    }
    if (rc != 0) throw NativeCallError(*fn_, "threw an exception at p = " + point_text(p.x, p.y, p.z) + ": " + err);
    return value;
}

void NativeCall::scalar_row(double x0, double y, double z, double h, std::size_t n, float* out) const {
    if (module_->crashed()) throw_first_crash(*module_);
    volatile std::size_t cursor = 0;
    char err[512];
    err[0] = '\0';
    int rc = 0;
    auto body = [&] { rc = fn_->scalar_row(&env_, args_.data(), x0, y, z, h, n, out, &cursor, err, sizeof err); };
    int sig = guarded(body);
    double x = x0 + static_cast<double>(cursor) * h;
    if (sig) {
        throw_crash(*module_, *fn_, std::string("crashed: ") + fault_description(sig) + " at p = " + point_text(x, y, z));
    }
    if (rc != 0) throw NativeCallError(*fn_, "threw an exception at p = " + point_text(x, y, z) + ": " + err);
}

MaterialId NativeCall::substance(const Vec3& p) const {
    if (module_->crashed()) throw_first_crash(*module_);
    double xyz[3] = {p.x, p.y, p.z};
    MaterialId id = kNoMaterial;
    char err[512];
    err[0] = '\0';
    int rc = 0;
    std::string bad;
    auto body = [&] {
        void* m = nullptr;
        rc = fn_->substance(&env_, args_.data(), xyz, &m, err, sizeof err);
        if (rc != 0) return;
        // Read inside the guard: a wild pointer returned by the function is its crash.
        try {
            id = env_holder_->material_of(m);
        } catch (const RuntimeError& e) {
            bad = e.what();
        }
    };
    if (int sig = guarded(body)) {
        throw_crash(*module_, *fn_, std::string("crashed: ") + fault_description(sig) + " at p = " +
                                        point_text(p.x, p.y, p.z));
    }
    if (rc != 0) throw NativeCallError(*fn_, "threw an exception at p = " + point_text(p.x, p.y, p.z) + ": " + err);
    if (!bad.empty()) throw NativeCallError(*fn_, bad + " at p = " + point_text(p.x, p.y, p.z));
    return id;
}

Box NativeCall::bounds() const {
    const NativeFunction* b = fn_->bounds;
    if (!b) return Box::infinite();
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    char err[512];
    err[0] = '\0';
    int rc = 0;
    auto body = [&] { rc = b->bounds_fn(&env_, bounds_args_.data(), lo, hi, err, sizeof err); };
    if (int sig = guarded(body)) {
        throw_crash(*module_, *b, std::string("crashed: ") + fault_description(sig));
    }
    if (rc != 0) throw NativeCallError(*b, std::string("threw an exception: ") + err);
    Box box{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    if (box.empty() || !box.finite())
        throw NativeCallError(*b, "gave an empty or infinite box: lo = " + point_text(lo[0], lo[1], lo[2]) +
                                      ", hi = " + point_text(hi[0], hi[1], hi[2]));
    return box;
}

FieldPtr make_native_field(std::shared_ptr<const NativeCall> call) {
    if (call->function().kind != NativeKind::Scalar)
        throw RuntimeError(ErrorKind::Internal, "C++ function '" + call->function().name + "' is not a scalar function");
    return std::make_shared<NativeField>(std::move(call));
}

Substance make_native_substance(std::shared_ptr<const NativeCall> call) {
    if (call->function().kind != NativeKind::Substance)
        throw RuntimeError(ErrorKind::Internal, "C++ function '" + call->function().name + "' is not a substance");
    Substance s;
    s.procedural_name = call->function().name;
    s.procedural = [call](const Vec3& p) { return call->substance(p); };
    return s;
}

}  // namespace strata
