// Embeds strata/script.h. With STRATA_EMBED_SCRIPT_HEADER defined the header
// emits an assembler .incbin of its own __FILE__ (an absolute path under the
// CMake build), so the bytes are exactly the file's. It is then also included
// normally, which makes this file's preprocessed text depend on the header's
// content (ccache in preprocessor mode then sees a change of the header).
#define STRATA_EMBED_SCRIPT_HEADER
#include "runtime/include/strata/script.h"
#undef STRATA_EMBED_SCRIPT_HEADER

#include "runtime/native_header.h"

extern "C" const char strata_script_header_text[];

namespace strata {

std::string_view script_header_text() { return std::string_view(strata_script_header_text); }

}  // namespace strata
