// Binding of lang::Program to the runtime. (Being written: for now every run
// stops with a clear error instead of doing nothing.)
#include "lang/cli/realize.h"

namespace strata::cli {

int realize_and_run(const lang::Program& program, const RunOptions&, lang::DiagnosticEngine& diags) {
    lang::SourceRange where;
    if (!program.globals.empty()) where = program.globals.back().second.range;
    diags.error(where, "building models is not implemented yet");
    return 70;
}

}  // namespace strata::cli
