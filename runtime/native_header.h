// The text of runtime/include/strata/script.h, embedded in the executable at
// build time (an .incbin in that header, see native_header.cpp), so modules
// can be compiled wherever the binary is moved: the host writes it into the
// native-module cache and points the compiler there.
#pragma once
#include <string_view>

namespace strata {

std::string_view script_header_text();

}  // namespace strata
