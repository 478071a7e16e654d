// The binding layer: turns the evaluator's typed description (lang::Program)
// into runtime objects (strata::Scene), runs the pipeline and writes outputs.
// This is the only place that knows both the language and the geometry.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "lang/description.h"
#include "lang/diagnostics.h"

namespace strata::cli {

struct RunOptions {
    std::vector<std::string> outputs;  // "-o FILE" or "-o NAME=FILE"
    std::vector<std::string> surfaces_dirs;  // --surfaces DIR
    std::vector<std::string> dump_fields;    // --dump-field NAME
    int resolution = 0;   // 0: default
    int threads = 0;      // 0: all cores
    int verbosity = 1;    // 0 -q, 1 normal, 2 -v
    std::size_t max_memory = std::size_t(8) << 30;
    bool native = true;   // false: --no-native
    bool improve = false;      // --improve: mesh improvement after the lattice (paper §4.4)
    std::string lattice;       // --lattice bcc|five (uniform), bisection|octree (adaptive); empty: the default
    bool repair = true;        // --no-repair turns off: fix the tets under 12 / over 162 degrees (local)
    bool fit_interfaces = true;  // --no-fit turns off: interface vertices fitted to their levels (LatticeOptions)
    std::size_t tets = 0;      // --tets N: simplification target (0: none) unless a volume sets tets
    std::string mesher;        // --mesher: "lattice" or "tetgen" ("" = lattice) unless a volume sets mesher
};

// Evaluates operations and writes outputs. Errors go to diags (located where
// possible). Returns a sysexits code (0 ok, 65 script/data error, 66 missing
// input, 70 internal, 73 cannot create output, 74 I/O).
int realize_and_run(const lang::Program& program, const RunOptions& options, lang::DiagnosticEngine& diags);

}  // namespace strata::cli
