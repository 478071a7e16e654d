// A sphere written as a C++ function in the script, compiled at run time,
// against the built-in sphere (runtime/implicit_fields.h), sampled on the same
// grid in the same program. Target: native / built-in <= 1.5 on grid
// sampling (the path the mesher uses). Per-point eval() through the Field
// interface is reported too (one guarded indirect call per point).
//
//   bench_native_field [cells=160] [repeats=5]
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "bench/bench_timing.h"
#include "lang/cli/bind_native.h"
#include "lang/evaluator.h"
#include "lang/parser.h"
#include "runtime/grid.h"
#include "runtime/implicit_fields.h"

using namespace strata;

namespace {

const char* kScript = R"(BALL = SPHERE { radius = 0.8 }
float SPHERE(Vec3f &p, float radius = 1.0) {
  return sqrt(p.x() * p.x() + p.y() * p.y() + p.z() * p.z()) - radius; }
)";

using strata::bench::seconds_since;

// Best of `repeats` (the least disturbed by other load on the machine).
template <class F>
double best_of(int repeats, F&& f) {
    double best = 1e30;
    for (int r = 0; r < repeats; ++r) {
        auto t0 = std::chrono::steady_clock::now();
        f();
        best = std::min(best, seconds_since(t0));
    }
    return best;
}

}  // namespace

int main(int argc, char** argv) {
    int cells = argc > 1 ? std::atoi(argv[1]) : 160;
    int repeats = argc > 2 ? std::atoi(argv[2]) : 5;

    lang::SourceFile file("bench.vol", kScript);
    lang::DiagnosticEngine diags;
    lang::Script script = lang::parse_script(file, diags);
    lang::Program program = lang::evaluate({&script}, {}, diags);
    if (diags.has_errors()) {
        std::fprintf(stderr, "%s", diags.render_to_string().c_str());
        return 1;
    }
    cli::RunOptions options;
    cli::NativeBinder binder(program, options, diags, [](const lang::NodePtr&) { return kNoMaterial; });
    auto t0 = std::chrono::steady_clock::now();
    FieldPtr native = binder.scalar_field(*program.global("BALL"));
    double build = seconds_since(t0);
    FieldPtr builtin = make_sphere({0, 0, 0}, 0.8);

    Grid grid = Grid::covering(Box{{-1, -1, -1}, {1, 1, 1}}, cells);
    std::vector<float> a, b;
    native->sample(grid, 0.1, a);  // warm up (pages, TBB threads)
    builtin->sample(grid, 0.1, b);
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(double(a[i]) - double(b[i])));

    double t_native = best_of(repeats, [&] { native->sample(grid, 0.1, a); });
    double t_builtin = best_of(repeats, [&] { builtin->sample(grid, 0.1, b); });

    // Per-point eval through the Field interface, on every thread.
    std::vector<double> c(grid.size());
    auto per_point = [&](const FieldPtr& f) {
        tbb::parallel_for(0, grid.nz, [&](int k) {
            for (int j = 0; j < grid.ny; ++j)
                for (int i = 0; i < grid.nx; ++i) c[grid.index(i, j, k)] = f->eval(grid.point(i, j, k));
        });
    };
    double e_native = best_of(repeats, [&] { per_point(native); });
    double e_builtin = best_of(repeats, [&] { per_point(builtin); });

    double n = static_cast<double>(grid.size());
    std::printf("native module: %s (%s, %.2f s)\n", binder.module()->object_path().c_str(),
                binder.module()->from_cache() ? "cached" : "compiled", build);
    std::printf("grid %d x %d x %d = %.0f points, best of %d\n", grid.nx, grid.ny, grid.nz, n, repeats);
    std::printf("max |native - built-in| = %.3g (float Vec3f vs double)\n", worst);
    std::printf("sample():  built-in %.1f ms (%.2f ns/pt)  native %.1f ms (%.2f ns/pt)  ratio %.2f\n",
                t_builtin * 1e3, t_builtin / n * 1e9, t_native * 1e3, t_native / n * 1e9, t_native / t_builtin);
    std::printf("eval():    built-in %.1f ms (%.2f ns/pt)  native %.1f ms (%.2f ns/pt)  ratio %.2f\n",
                e_builtin * 1e3, e_builtin / n * 1e9, e_native * 1e3, e_native / n * 1e9, e_native / e_builtin);
    bool ok = t_native / t_builtin <= 1.5;
    std::printf("%s: sample() ratio %.2f %s 1.5\n", ok ? "PASS" : "FAIL", t_native / t_builtin, ok ? "<=" : ">");
    return ok ? 0 : 1;
}
