// C++ functions written in the script (paper §2.2): compiled at run time,
// bound by key with C++ defaults, located compile errors, the module cache,
// crash reporting, --no-native, and the scripts in scripts/native/.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "lang/cli/bind_native.h"
#include "lang/evaluator.h"
#include "lang/parser.h"
#include "runtime/grid.h"
#include "runtime/material.h"
#include "runtime/model_io.h"
#include "runtime/native_header.h"
#include "runtime/noise.h"
#include "support/test_support.h"

namespace strata {
namespace {
namespace fs = std::filesystem;

// One cache for the whole test program: modules of identical sources are
// compiled once.
const std::string& shared_cache() {
    static const std::string dir = test::temp_dir("native-cache").string();
    return dir;
}

// A parsed and evaluated script with a binder over it.
struct Bound {
    std::vector<std::unique_ptr<lang::SourceFile>> files;
    std::vector<lang::Script> scripts;
    lang::DiagnosticEngine diags;
    lang::Program program;
    MaterialTable materials;
    std::unique_ptr<cli::NativeBinder> binder;

    const lang::DValue& global(const std::string& name) const {
        const lang::DValue* v = program.global(name);
        if (!v) throw std::runtime_error("no global " + name);
        return *v;
    }
    MaterialId id(const std::string& name) const { return materials.find(name); }
};

std::unique_ptr<Bound> bind_script(const std::string& path, const std::string& text, cli::RunOptions options = {},
                            NativeBuildOptions build = {}) {
    auto b = std::make_unique<Bound>();
    b->files.push_back(std::make_unique<lang::SourceFile>(path, text));
    b->scripts.push_back(lang::parse_script(*b->files.back(), b->diags));
    std::vector<const lang::Script*> ptrs{&b->scripts.back()};
    b->program = lang::evaluate(ptrs, lang::EvalOptions{}, b->diags);
    if (build.cache_dir.empty()) build.cache_dir = shared_cache();
    Bound* self = b.get();
    b->binder = std::make_unique<cli::NativeBinder>(
        b->program, options, b->diags,
        [self](const lang::NodePtr& n) {
            const lang::DValue* name = n->arg("name");
            Material m;
            m.name = name ? std::get<std::string>(name->data) : n->assigned_name;
            return self->materials.add(m);
        },
        build);
    return b;
}

const char* kStriped = R"(CANDY_LAYER = exterior_layer {
  material = STRIPED_CHOCOLATE
  thickness = 0.05 }

CHOCOLATE = material {
  color = { 0.31 0.17 0.15 } }

WHITE_CHOCOLATE = material {
  color = { 0.93 0.88 0.78 } }

Material* STRIPED_CHOCOLATE(Vec3f &p) {
  if (p.y() < 0.2) return Lookup("WHITE_CHOCOLATE");
  if ((p.x() > -0.9 && p.x() < -0.7) ||
      (p.x() > -0.5 && p.x() < -0.3) ||
      (p.x() > -0.1 && p.x() < 0.1) ||
      (p.x() > 0.3 && p.x() < 0.5) ||
      (p.x() > 0.7 && p.x() < 0.9))
    return Lookup("CHOCOLATE");
  return Lookup("WHITE_CHOCOLATE"); }
)";

// The paper's stripes, written again here in plain C++ (single precision, as
// Vec3f), as the reference the compiled function is compared with.
bool reference_stripe(float x, float y) {
    if (y < 0.2f) return false;
    return (x > -0.9f && x < -0.7f) || (x > -0.5f && x < -0.3f) || (x > -0.1f && x < 0.1f) ||
           (x > 0.3f && x < 0.5f) || (x > 0.7f && x < 0.9f);
}

const lang::DValue& layer_material(const Bound& b, const std::string& layer) {
    return *cli::require_node(b.global(layer), "layer").arg("material");
}

TEST(NativeFunctions, StripedChocolateMatchesThePaperEverywhere) {
    auto b = bind_script("striped.vol", kStriped);
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    Substance s = b->binder->substance(layer_material(*b, "CANDY_LAYER"));
    ASSERT_TRUE(s.is_procedural());
    EXPECT_EQ(s.procedural_name, "STRIPED_CHOCOLATE");
    MaterialId choc = b->id("CHOCOLATE"), white = b->id("WHITE_CHOCOLATE");
    ASSERT_NE(choc, kNoMaterial);
    ASSERT_NE(white, kNoMaterial);
    int stripes = 0;
    for (int i = 0; i <= 200; ++i)
        for (int j = 0; j <= 40; ++j) {
            double x = -1.0 + i * 0.01 + 0.0013, y = -0.5 + j * 0.025, z = 0.3;
            bool expect = reference_stripe(static_cast<float>(x), static_cast<float>(y));
            ASSERT_EQ(s.at({x, y, z}), expect ? choc : white) << "at " << x << " " << y;
            stripes += expect;
        }
    EXPECT_GT(stripes, 500);
}

// The boundaries of the stripes, found by bisection on the compiled function,
// are the planes x = +-0.1, +-0.3, ... and y = 0.2 (to float precision). (The
// mesh-based check, h/8 on the tet model, waits for the binding layer.)
TEST(NativeFunctions, StripeBoundariesAreThePlanesTheFunctionDefines) {
    auto b = bind_script("striped.vol", kStriped);
    Substance s = b->binder->substance(layer_material(*b, "CANDY_LAYER"));
    std::vector<double> found;
    double step = 0.013;
    for (double x = -1.0; x + step < 1.0; x += step) {
        MaterialId a = s.at({x, 0.6, 0}), c = s.at({x + step, 0.6, 0});
        if (a == c) continue;
        double lo = x, hi = x + step;
        for (int k = 0; k < 50; ++k) {
            double mid = 0.5 * (lo + hi);
            (s.at({mid, 0.6, 0}) == a ? lo : hi) = mid;
        }
        found.push_back(0.5 * (lo + hi));
    }
    std::vector<double> planes = {-0.9, -0.7, -0.5, -0.3, -0.1, 0.1, 0.3, 0.5, 0.7, 0.9};
    ASSERT_EQ(found.size(), planes.size());
    for (std::size_t i = 0; i < planes.size(); ++i) EXPECT_NEAR(found[i], planes[i], 1e-6);
    // The horizontal boundary y = 0.2 inside a stripe (x = 0).
    double lo = 0.0, hi = 0.5;
    for (int k = 0; k < 50; ++k) {
        double mid = 0.5 * (lo + hi);
        (s.at({0, mid, 0}) == b->id("WHITE_CHOCOLATE") ? lo : hi) = mid;
    }
    EXPECT_NEAR(lo, 0.2, 1e-6);
}

const char* kBall = R"(BIG = BALL { radius = 0.8 }
MOVED = BALL { center = { 0.25 0 0 } }
PLAIN = BALL
float BALL(Vec3f &p, float radius = 0.5, Vec3f center = Vec3f(0, 0, 0)) {
  return (p - center).length() - radius; }
float TWICE(Vec3f &p, float r = 0.125 * 2.0 + HALF_EXTRA()) { return p.length() - r; }
float HALF_EXTRA() { return 0.25; }
SMALL = TWICE
)";

TEST(NativeFunctions, NamedArgumentsAndCppDefaults) {
    auto b = bind_script("ball.vol", kBall);
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    FieldPtr big = b->binder->scalar_field(b->global("BIG"));
    FieldPtr plain = b->binder->scalar_field(b->global("PLAIN"));
    FieldPtr moved = b->binder->scalar_field(b->global("MOVED"));
    // radius given: 0.8; left out: the C++ default 0.5.
    EXPECT_NEAR(big->eval({0, 0, 0}), -0.8, 1e-6);
    EXPECT_NEAR(big->eval({1, 0, 0}), 0.2, 1e-6);
    EXPECT_NEAR(plain->eval({0, 0, 0}), -0.5, 1e-6);
    EXPECT_NEAR(plain->eval({0, 2, 0}), 1.5, 1e-6);
    EXPECT_NEAR(moved->eval({0.25, 0, 0}), -0.5, 1e-6);
    // A default that is a C++ expression calling another function of the
    // script (defined after its use): 0.125 * 2 + 0.25.
    FieldPtr small = b->binder->scalar_field(b->global("SMALL"));
    EXPECT_NEAR(small->eval({0, 0, 0}), -0.5, 1e-6);
    // No bounds companion: the field's extent is unknown.
    EXPECT_FALSE(big->bounds().finite());

    // Volumes from sampling on a grid: 4/3 pi r^3 for the radius used.
    Grid g = Grid::covering(Box{{-1, -1, -1}, {1, 1, 1}}, 60);
    for (auto [field, r] : {std::pair{big, 0.8}, std::pair{plain, 0.5}}) {
        std::vector<float> v;
        field->sample(g, 0.1, v);
        std::size_t inside = 0;
        for (float x : v) inside += x < 0;
        double volume = inside * g.h * g.h * g.h, expect = 4.0 / 3.0 * M_PI * r * r * r;
        EXPECT_NEAR(volume, expect, 0.03 * expect) << "radius " << r;
    }
}

TEST(NativeFunctions, RowSamplingEqualsPointEvaluation) {
    auto b = bind_script("ball.vol", kBall);
    FieldPtr big = b->binder->scalar_field(b->global("BIG"));
    Grid g{{-0.7, -0.3, -0.9}, 0.037, 23, 17, 19};
    std::vector<float> v;
    big->sample(g, 1.0, v);
    ASSERT_EQ(v.size(), g.size());
    for (int k = 0; k < g.nz; ++k)
        for (int j = 0; j < g.ny; ++j)
            for (int i = 0; i < g.nx; ++i)
                ASSERT_EQ(v[g.index(i, j, k)], static_cast<float>(big->eval(g.point(i, j, k))));
}

TEST(NativeFunctions, SamplingIsTheSameForAnyThreadCount) {
    auto b = bind_script("turb.vol", R"(T = TURB
float TURB(Vec3f &p) { return p.length() - 0.5f - 0.1f * turbulence(p * 3.0f, 5); }
)");
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    FieldPtr t = b->binder->scalar_field(b->global("T"));
    Grid g = Grid::covering(Box{{-1, -1, -1}, {1, 1, 1}}, 40);
    std::vector<float> one, many;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        t->sample(g, 1.0, one);
    }
    t->sample(g, 1.0, many);
    EXPECT_EQ(one, many);
}

TEST(NativeFunctions, NoiseAndTurbulenceAreTheRuntimes) {
    auto b = bind_script("noise.vol", R"(N = NOISY
T = TURB
float NOISY(Vec3f &p) { return noise(p); }
float TURB(Vec3f &p) { return turbulence(p * 2.0f, 4); }
)");
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    FieldPtr n = b->binder->scalar_field(b->global("N"));
    FieldPtr t = b->binder->scalar_field(b->global("T"));
    double spread = 0;
    for (int i = 0; i < 50; ++i) {
        float x = 0.137f * i, y = 0.71f - 0.05f * i, z = 0.3f;
        double expect_n = static_cast<float>(perlin_noise(Vec3{x, y, z}));
        double expect_t = static_cast<float>(turbulence(Vec3{2.0f * x, 2.0f * y, 2.0f * z}, 4));
        EXPECT_EQ(n->eval({x, y, z}), expect_n);
        EXPECT_EQ(t->eval({x, y, z}), expect_t);
        spread += std::fabs(expect_n);
    }
    EXPECT_GT(spread, 1.0);  // not all zero
}

TEST(NativeFunctions, LookupFloatReadsScriptNumbersAndLookupErrorsAreReported) {
    auto b = bind_script("lookup.vol", R"(SIZE = 0.75
WRONG = BAD_LOOKUP
F = SIZED
float SIZED(Vec3f &p) { return p.x() - LookupFloat("SIZE"); }
float BAD_LOOKUP(Vec3f &p) { Material *m = Lookup("SIZE"); return m ? 1 : 0; }
)");
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    EXPECT_NEAR(b->binder->scalar_field(b->global("F"))->eval({1, 0, 0}), 0.25, 1e-6);
    FieldPtr wrong = b->binder->scalar_field(b->global("WRONG"));
    try {
        wrong->eval({0, 0, 0});
        FAIL() << "expected an error";
    } catch (const NativeCallError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "C++ function 'BAD_LOOKUP' threw an exception at p = (0, 0, 0): Lookup(\"SIZE\"): 'SIZE' is a "
                  "number, not a material (use LookupFloat) (defined at lookup.vol:5:1)");
    }
}

TEST(NativeFunctions, BoundsCompanionGivesTheFieldsBox) {
    auto b = bind_script("bounded.vol", R"(B = BALL { radius = 0.3 }
float BALL(Vec3f &p, float radius = 0.5) { return p.length() - radius; }
void BALL_bounds(Vec3f &lo, Vec3f &hi, float radius = 0.5) {
  lo = Vec3f(-radius, -radius, -radius); hi = Vec3f(radius, radius, radius); }
)");
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    Box box = b->binder->scalar_field(b->global("B"))->bounds();
    ASSERT_TRUE(box.finite());
    EXPECT_NEAR(box.lo.x, -0.3, 1e-6);
    EXPECT_NEAR(box.hi.z, 0.3, 1e-6);
}

// Every C++ function of the repository's scripts compiles as written; the
// ones that need the tool API (Model, Particle) wait for it.
TEST(NativeFunctions, EveryScriptFunctionInTheRepositoryCompiles) {
    // One translation unit holds one definition of a name: functions go into
    // batches, a name defined differently by two scripts into another batch;
    // the same definition in several scripts is compiled once.
    std::vector<std::vector<NativeFunctionSource>> batches;
    std::set<std::pair<std::string, std::string>> compiled;
    std::vector<std::string> tools;
    std::vector<std::unique_ptr<lang::SourceFile>> files;
    for (const char* folder : {"scripts/paper", "scripts/native"}) {
        for (const auto& entry : fs::directory_iterator(fs::path(STRATA_SOURCE_DIR) / folder)) {
            if (entry.path().extension() != ".vol") continue;
            files.push_back(std::make_unique<lang::SourceFile>(entry.path().string(), test::read_file(entry.path())));
            lang::DiagnosticEngine diags;
            lang::Script script = lang::parse_script(*files.back(), diags);
            ASSERT_FALSE(diags.has_errors()) << diags.render_to_string();
            for (const lang::Statement& st : script.statements) {
                if (st.kind != lang::StatementKind::CppFunction || !st.cpp) continue;
                const lang::CppFunction& f = *st.cpp;
                if (!compiled.insert({f.name, std::string(f.range.text())}).second) continue;
                NativeFunctionSource src;
                src.name = f.name;
                src.return_type = f.return_type;
                src.file = files.back()->path();
                src.line = f.range.line();
                src.column = f.range.column();
                src.source = std::string(f.range.text());
                for (const lang::CppParam& p : f.params) src.params.push_back({p.type, p.name, p.default_text, 0, 0});
                if (needs_tool_api(src)) tools.push_back(f.name);
                std::size_t b = 0;
                while (b < batches.size() && std::any_of(batches[b].begin(), batches[b].end(),
                                                         [&](const NativeFunctionSource& x) { return x.name == f.name; }))
                    ++b;
                if (b == batches.size()) batches.emplace_back();
                batches[b].push_back(std::move(src));
            }
        }
    }
    NativeBuildOptions build;
    build.cache_dir = shared_cache();
    std::set<std::string> loaded, excluded;
    for (const auto& batch : batches) {
        std::shared_ptr<NativeModule> m;
        try {
            m = NativeModule::build(batch, build);
        } catch (const NativeCompileError& e) {
            FAIL() << e.output();
        }
        for (const NativeFunction& f : m->functions()) loaded.insert(f.name);
        excluded.insert(m->excluded().begin(), m->excluded().end());
    }
    for (const char* name : {"STRIPED_CHOCOLATE", "DIAGONAL", "TRUNK", "BRICK_PAVING", "BUMPY", "GROUND_PLANE"})
        EXPECT_TRUE(loaded.count(name)) << name;
    EXPECT_EQ(excluded, std::set<std::string>(tools.begin(), tools.end()));
    for (const char* name : {"HAMMER", "POLISH", "WASH", "REMOVE_DIRT", "CLINGING"}) EXPECT_TRUE(excluded.count(name)) << name;
}

// --- the cache -------------------------------------------------------------

TEST(NativeModuleCache, SecondBuildCompilesNothing) {
    fs::path dir = test::temp_dir("native-count");
    fs::path counter = dir / "count";
    fs::path cxx = dir / "counting-cxx";
    test::write_file(cxx, "#!/bin/sh\necho run >> '" + counter.string() + "'\nexec c++ \"$@\"\n");
    fs::permissions(cxx, fs::perms::owner_all);
    NativeBuildOptions build;
    build.cache_dir = (dir / "cache").string();
    build.compiler = cxx.string();
    std::vector<std::string> log;
    build.log = [&](const std::string& line) { log.push_back(line); };
    NativeFunctionSource f;
    f.name = "ONE";
    f.return_type = "float";
    f.params = {{"Vec3f &", "p", "", 0, 0}};
    f.file = "one.vol";
    f.source = "float ONE(Vec3f &p) { return 1.0f; }";
    auto first = NativeModule::build({f}, build);
    EXPECT_FALSE(first->from_cache());
    auto second = NativeModule::build({f}, build);
    EXPECT_TRUE(second->from_cache());
    EXPECT_EQ(test::read_file(counter), "run\n");  // the compiler ran once
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(log.back(), "using cached native module " + second->object_path());
    // Any change of the source is a new key, and a new compile.
    f.source = "float ONE(Vec3f &p) { return 2.0f; }";
    auto third = NativeModule::build({f}, build);
    EXPECT_FALSE(third->from_cache());
    EXPECT_EQ(test::read_file(counter), "run\nrun\n");
    EXPECT_NE(third->object_path(), first->object_path());
}

TEST(NativeModuleCache, ModulesOfOtherAbiVersionsAreRebuilt) {
    fs::path dir = test::temp_dir("native-abi");
    NativeBuildOptions build;
    build.cache_dir = dir.string();
    NativeFunctionSource f;
    f.name = "ONE";
    f.return_type = "float";
    f.params = {{"Vec3f &", "p", "", 0, 0}};
    f.file = "one.vol";
    f.source = "float ONE(Vec3f &p) { return 1.0f; }";
    auto first = NativeModule::build({f}, build);
    std::string so = first->object_path();
    first.reset();
    // A module that says it is of another ABI, in the place of the cached one.
    fs::path fake = dir / "fake.cpp";
    test::write_file(fake, "extern \"C\" const int strata_abi_version = 9999;\n");
    auto r = test::run_command("c++ -shared -fPIC -o '" + so + "' '" + fake.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> log;
    build.log = [&](const std::string& line) { log.push_back(line); };
    auto again = NativeModule::build({f}, build);
    EXPECT_FALSE(again->from_cache());
    ASSERT_FALSE(log.empty());
    EXPECT_NE(log.front().find("built for ABI version 9999"), std::string::npos) << log.front();
    ASSERT_NE(again->find("ONE"), nullptr);
}

TEST(NativeModuleCache, EmbeddedHeaderIsTheSourceTreesFile) {
    EXPECT_EQ(std::string(script_header_text()),
              test::read_file(fs::path(STRATA_SOURCE_DIR) / "runtime/include/strata/script.h"));
}

// --- errors ------------------------------------------------------------------

bool compiler_is_gcc() {
    auto r = test::run_command("c++ --version");
    return r.out.find("Free Software Foundation") != std::string::npos;
}

TEST(NativeErrors, CompileErrorsAreReportedAtScriptPositions) {
    std::string text = kStriped;
    text.replace(text.find("p.y() < 0.2"), 11, "p.y() < BASE_LEVEL");
    auto b = bind_script("striped.vol", text);
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    try {
        b->binder->substance(layer_material(*b, "CANDY_LAYER"));
        FAIL() << "expected a compile error";
    } catch (const cli::BindError& e) {
        EXPECT_EQ(e.code, 65);
        EXPECT_EQ(e.message, "");  // already reported
    }
    std::string out = b->diags.render_to_string();
    ASSERT_EQ(b->diags.error_count(), 1) << out;
    const lang::Diagnostic& d = b->diags.diagnostics()[0];
    EXPECT_EQ(d.range.line(), 12);
    EXPECT_EQ(d.range.column(), 15);
    EXPECT_EQ(d.range.text(), "BASE_LEVEL");
    if (!compiler_is_gcc()) GTEST_SKIP() << "message text checked for GCC only";
    EXPECT_EQ(out,
              "striped.vol:12:15: error: 'BASE_LEVEL' was not declared in this scope\n"
              "      if (p.y() < BASE_LEVEL) return Lookup(\"WHITE_CHOCOLATE\");\n"
              "                  ^~~~~~~~~~\n");
}

TEST(NativeErrors, ErrorsInDefaultsAndMissingReturnsAreLocated) {
    auto b = bind_script("defaults.vol", R"(A = F
float F(Vec3f &p,
        float r = UNKNOWN_DEFAULT) {
  if (p.x() > r) return 1.0f; }
)");
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    EXPECT_THROW(b->binder->scalar_field(b->global("A")), cli::BindError);
    ASSERT_EQ(b->diags.error_count(), 2) << b->diags.render_to_string();
    const auto& ds = b->diags.diagnostics();
    std::vector<std::pair<int, int>> at;
    for (auto& d : ds) at.push_back({d.range.line(), d.range.column()});
    std::sort(at.begin(), at.end());
    EXPECT_EQ(at[0], std::make_pair(3, 19));  // the default, where it is written
    EXPECT_EQ(at[1].first, 4);                 // control reaches the end of F
}

TEST(NativeErrors, CrashesAndExceptionsNameTheFunction) {
    auto b = bind_script("crash.vol", R"(SEGV = CRASHY
FPE = DIVIDE { by = 0 }
THROW = THROWS
float CRASHY(Vec3f &p) {
  volatile int *q = nullptr;
  return p.x() + *q; }
float DIVIDE(Vec3f &p, int by = 1) {
  volatile int n = 7;
  return n / by; }
float THROWS(Vec3f &p) {
  if (p.x() > 0.5f) throw std::runtime_error("too far right");
  return 0; }
)");
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    FieldPtr segv = b->binder->scalar_field(b->global("SEGV"));
    FieldPtr fpe = b->binder->scalar_field(b->global("FPE"));
    FieldPtr thr = b->binder->scalar_field(b->global("THROW"));
    EXPECT_EQ(thr->eval({0, 0, 0}), 0.0);
    try {
        thr->eval({0.75, 0, 0});
        FAIL();
    } catch (const NativeCallError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "C++ function 'THROWS' threw an exception at p = (0.75, 0, 0): too far right (defined at "
                  "crash.vol:10:1)");
        cli::BindError located = b->binder->located(e);
        EXPECT_EQ(located.code, 70);
        EXPECT_EQ(located.range.text(), "THROWS");
        EXPECT_EQ(located.message, "C++ function 'THROWS' threw an exception at p = (0.75, 0, 0): too far right");
    }
    // A crash while sampling on worker threads comes back as one error.
    Grid g = Grid::covering(Box{{-1, -1, -1}, {1, 1, 1}}, 16);
    std::vector<float> v;
    try {
        fpe->sample(g, 1.0, v);
        FAIL();
    } catch (const NativeCallError& e) {
        EXPECT_EQ(e.function(), "DIVIDE");
        EXPECT_NE(std::string(e.what()).find("crashed: arithmetic exception"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("(SIGFPE)"), std::string::npos) << e.what();
    }
    // After a crash the module is not trusted again: every later call, of any
    // function, reports the first crash (whichever worker thread hit it).
    try {
        segv->eval({0.5, 0.25, 0});
        FAIL();
    } catch (const NativeCallError& e) {
        EXPECT_EQ(e.function(), "DIVIDE");
        EXPECT_EQ(std::string(e.what()).rfind("C++ function 'DIVIDE' crashed: arithmetic exception, e.g. integer division by zero (SIGFPE) at p = (", 0),
                  0u)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("(defined at crash.vol:7:1)"), std::string::npos) << e.what();
    }
}

TEST(NativeErrors, SegmentationFaultAndStackOverflowAreCaught) {
    auto b = bind_script("segv.vol", R"(SEGV = CRASHY
float CRASHY(Vec3f &p) {
  volatile int *q = nullptr;
  return p.x() + *q; }
)");
    ASSERT_FALSE(b->diags.has_errors()) << b->diags.render_to_string();
    try {
        b->binder->scalar_field(b->global("SEGV"))->eval({0.5, 0.25, 0});
        FAIL();
    } catch (const NativeCallError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "C++ function 'CRASHY' crashed: segmentation fault (SIGSEGV) at p = (0.5, 0.25, 0) (defined at "
                  "segv.vol:2:1)");
    }
    auto deep = bind_script("deep.vol", R"(DEEP = RECURSE
float RECURSE(Vec3f &p) {
  volatile char pad[4096];
  pad[0] = 1;
  Vec3f q = p * 1.0001f;
  return RECURSE(q) + pad[0]; }
)");
    ASSERT_FALSE(deep->diags.has_errors()) << deep->diags.render_to_string();
    try {
        deep->binder->scalar_field(deep->global("DEEP"))->eval({1, 0, 0});
        FAIL();
    } catch (const NativeCallError& e) {
        EXPECT_NE(std::string(e.what()).find("crashed: segmentation fault (SIGSEGV)"), std::string::npos) << e.what();
    }
}

TEST(NativeErrors, NoNativeRefusesTheFirstFunctionItNeeds) {
    cli::RunOptions options;
    options.native = false;
    auto b = bind_script("striped.vol", kStriped, options);
    ASSERT_FALSE(b->diags.has_errors());
    try {
        b->binder->substance(layer_material(*b, "CANDY_LAYER"));
        FAIL();
    } catch (const cli::BindError& e) {
        EXPECT_EQ(e.code, 65);
        EXPECT_EQ(e.message,
                  "'STRIPED_CHOCOLATE' is a C++ function of the script; --no-native does not compile C++ functions");
        EXPECT_EQ(e.range.text(), "STRIPED_CHOCOLATE");
        EXPECT_EQ(e.range.line(), 2);
    }
    EXPECT_EQ(b->binder->module(), nullptr);
}

TEST(NativeErrors, WrongKindIsReportedAtTheUse) {
    auto b = bind_script("kind.vol", R"(F = BALL
float BALL(Vec3f &p) { return p.length() - 0.5f; }
)");
    try {
        b->binder->substance(b->global("F"));
        FAIL();
    } catch (const cli::BindError& e) {
        EXPECT_EQ(e.code, 65);
        EXPECT_EQ(e.message,
                  "'BALL' is a scalar function 'float F(Vec3f &p, ...)', but a procedural substance "
                  "'Material* F(Vec3f &p, ...)' is needed here");
    }
}

// --- through the strata executable ------------------------------------------

fs::path native_script(const std::string& name) { return fs::path(STRATA_SOURCE_DIR) / "scripts/native" / name; }

// `strata ARGS` with its own module cache (XDG_CACHE_HOME) in `dir`.
test::RunResult run_with_cache(const fs::path& dir, const std::string& args, const std::string& env = "") {
    return test::run_command("XDG_CACHE_HOME='" + (dir / "cache").string() + "' " + env + " '" + STRATA_EXE + "' " + args,
                             dir);
}

// Until the binding layer calls NativeBinder, `strata run` refuses script C++.
#define SKIP_UNLESS_WIRED(result)                                                                  \
    if ((result).err.find("compiling script C++ is not available yet") != std::string::npos)       \
    GTEST_SKIP() << "the binding layer does not call NativeBinder yet: " << (result).err

TEST(NativeCli, CheckReportsSignatureMisuseWithoutCompiling) {
    fs::path dir = test::temp_dir("native-check");
    test::write_file(dir / "sig.vol", R"(L = exterior_layer {
  material = BALL
  thickness = 0.1 }
W = volume { distance_field = BALL { radios = 3 } layers = { L } }
float BALL(Vec3f &p, float radius = 0.5) { return p.length() - radius; }
float sphere(Vec3f &p) { return p.length() - 1; }
)");
    // A compiler that fails loudly: `check` must never run it.
    auto r = run_with_cache(dir, "check sig.vol", "STRATA_CXX=/bin/false");
    EXPECT_EQ(r.exit_code, 65);
    EXPECT_EQ(r.err,
              "sig.vol:6:7: error: C++ function 'sphere' has the name of a built-in\n"
              "    float sphere(Vec3f &p) { return p.length() - 1; }\n"
              "          ^~~~~~\n"
              "sig.vol:2:14: error: wrong type for 'material' of 'exterior_layer': expected substance, got function\n"
              "      material = BALL\n"
              "                 ^~~~\n"
              "sig.vol:4:38: error: unknown key 'radios' for 'BALL'\n"
              "    W = volume { distance_field = BALL { radios = 3 } layers = { L } }\n"
              "                                         ^~~~~~\n"
              "sig.vol:4:38: note: did you mean 'radius'?\n"
              "    W = volume { distance_field = BALL { radios = 3 } layers = { L } }\n"
              "                                         ^~~~~~\n");
    EXPECT_FALSE(fs::exists(dir / "cache" / "strata"));
}

// The stripes on the mesh: every tet the stripe layer gives CHOCOLATE lies in
// a band of the function, to h/8 (the mesher subdivides along the
// function's boundaries), and every band has such tets.
TEST(NativeCli, StripedCandyRunsAndStripesFollowTheFunction) {
    fs::path dir = test::temp_dir("native-run");
    auto r = run_with_cache(dir, "run '" + native_script("striped_chocolate.vol").string() +
                                     "' -o candy.vtu --resolution 24");
    SKIP_UNLESS_WIRED(r);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    TetModel model = read_model((dir / "candy.vtu").string());
    MaterialId choc = model.materials.find("CHOCOLATE");
    ASSERT_NE(choc, kNoMaterial);
    double h = 0;  // the lattice spacing: the largest x extent of a tet
    for (int32_t t = 0; t < model.num_tets(); ++t) {
        double lo = 1e9, hi = -1e9;
        for (int k = 0; k < 4; ++k) {
            double x = model.positions[model.tets[t][k]].x;
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
        h = std::max(h, hi - lo);
    }
    ASSERT_GT(h, 0);
    const double bands[5][2] = {{-0.9, -0.7}, {-0.5, -0.3}, {-0.1, 0.1}, {0.3, 0.5}, {0.7, 0.9}};
    int in_band[5] = {0, 0, 0, 0, 0};
    for (int32_t t = 0; t < model.num_tets(); ++t) {
        if (model.tet_material[t] != choc) continue;
        bool above = true;  // above the candy (its top is y = 0.4): the striped layer
        for (int k = 0; k < 4; ++k) above = above && model.positions[model.tets[t][k]].y > 0.41;
        if (!above) continue;
        int band = -1;
        for (int b = 0; b < 5 && band < 0; ++b) {
            bool inside = true;
            for (int k = 0; k < 4; ++k) {
                double x = model.positions[model.tets[t][k]].x;
                inside = inside && x >= bands[b][0] - h / 8 && x <= bands[b][1] + h / 8;
            }
            if (inside) band = b;
        }
        ASSERT_GE(band, 0) << "a chocolate tet of the striped layer outside every stripe, h = " << h;
        ++in_band[band];
    }
    for (int b = 0; b < 5; ++b) EXPECT_GT(in_band[b], 0) << "band " << b;

    // A second run compiles nothing.
    auto again = run_with_cache(dir, "run -v '" + native_script("striped_chocolate.vol").string() +
                                         "' -o candy2.vtu --resolution 24");
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_NE(again.err.find("strata: using cached native module " + (dir / "cache").string() + "/strata/native/"),
              std::string::npos)
        << again.err;
    EXPECT_EQ(again.err.find("compiling"), std::string::npos) << again.err;
}

TEST(NativeCli, EveryNativeScriptRuns) {
    for (const char* name : {"bumpy.vol", "diagonal.vol", "trunk.vol", "ground_plane.vol"}) {
        fs::path dir = test::temp_dir("native-script");
        auto r = run_with_cache(dir, "run '" + native_script(name).string() + "' -o out.vtu --resolution 16");
        SKIP_UNLESS_WIRED(r);
        EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
        EXPECT_TRUE(fs::exists(dir / "out.vtu")) << name;
    }
}

const char* kCliBall = R"(BALL_VOLUME = volume {
  distance_field = BALL
  layers = {
    interior_layer {
      material = STUFF
      thickness = fill } } }
STUFF = material { color = { 1 0 0 } }
BOX_BOUNDS = box { size = { 2 2 2 } }
)";

TEST(NativeCli, CompileErrorExitsWith65AtTheScriptPosition) {
    fs::path dir = test::temp_dir("native-cli-error");
    test::write_file(dir / "ball.vol", std::string(kCliBall) + R"(float BALL(Vec3f &p) {
  return p.length() - RADIUS; }
void BALL_bounds(Vec3f &lo, Vec3f &hi) { lo = Vec3f(-1, -1, -1); hi = Vec3f(1, 1, 1); }
)");
    auto r = run_with_cache(dir, "run ball.vol -o ball.vtu --resolution 8");
    SKIP_UNLESS_WIRED(r);
    EXPECT_EQ(r.exit_code, 65) << r.err;
    if (compiler_is_gcc()) {
        EXPECT_EQ(r.err,
                  "ball.vol:10:23: error: 'RADIUS' was not declared in this scope\n"
                  "      return p.length() - RADIUS; }\n"
                  "                          ^~~~~~\n");
    }
    EXPECT_FALSE(fs::exists(dir / "ball.vtu"));
}

TEST(NativeCli, CrashExitsWith70NamingTheFunctionAndWritesNothing) {
    fs::path dir = test::temp_dir("native-cli-crash");
    test::write_file(dir / "ball.vol", std::string(kCliBall) + R"(float BALL(Vec3f &p) {
  volatile int *q = nullptr;
  if (p.x() > 0.5f) return *q;
  return p.length() - 0.8f; }
void BALL_bounds(Vec3f &lo, Vec3f &hi) { lo = Vec3f(-1, -1, -1); hi = Vec3f(1, 1, 1); }
)");
    auto r = run_with_cache(dir, "run ball.vol -o ball.vtu --resolution 8");
    SKIP_UNLESS_WIRED(r);
    EXPECT_EQ(r.exit_code, 70) << r.err;
    EXPECT_NE(r.err.find("C++ function 'BALL' crashed: segmentation fault (SIGSEGV) at p = ("), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("ball.vol:9:"), std::string::npos) << r.err;  // where BALL is defined
    EXPECT_FALSE(fs::exists(dir / "ball.vtu"));
    for (auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find("ball.vtu"), std::string::npos) << e.path();
}

TEST(NativeCli, NoNativeRefusesTheScriptNamingTheFunction) {
    fs::path dir = test::temp_dir("native-cli-nonative");
    auto r = run_with_cache(dir, "run --no-native '" + native_script("striped_chocolate.vol").string() +
                                     "' -o candy.vtu --resolution 8");
    SKIP_UNLESS_WIRED(r);
    EXPECT_EQ(r.exit_code, 65) << r.err;
    EXPECT_NE(r.err.find("error: 'STRIPED_CHOCOLATE' is a C++ function of the script; --no-native does not compile "
                         "C++ functions"),
              std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "candy.vtu"));
    EXPECT_FALSE(fs::exists(dir / "cache" / "strata" / "native"));
}

}  // namespace
}  // namespace strata
