// The strata executable: the command line lives in lang/cli/cli.cpp.
#include <exception>
#include <iostream>

#include "lang/cli/cli.h"
#include "runtime/huge_pages.h"

int main(int argc, char** argv) {
    strata::keep_freed_memory();  // runtime/huge_pages.h: a reused block is not faulted in again
    // Nothing may escape as a crash: an unexpected exception is an internal error.
    try {
        int code = strata::cli::run_command_line(argc, argv, std::cout, std::cerr);
        std::cout.flush();
        if (!std::cout) {
            std::cerr << "strata: error: cannot write to standard output\n";
            return code == 0 ? strata::cli::kIOError : code;
        }
        return code;
    } catch (const std::bad_alloc&) {
        std::cerr << "strata: error: out of memory (try a lower --resolution or --max-memory)\n";
        return strata::cli::kInternal;
    } catch (const std::exception& e) {
        std::cerr << "strata: error: internal error: " << e.what() << "\n";
        return strata::cli::kInternal;
    } catch (...) {
        std::cerr << "strata: error: internal error (unknown exception)\n";
        return strata::cli::kInternal;
    }
}
