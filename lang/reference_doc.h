// Documentation generated from the built-in table: docs/reference.md
// (`strata doc --markdown`) and the text of `strata doc [NAME]`.
#pragma once
#include <string>

#include "lang/builtins.h"

namespace strata::lang {

std::string reference_markdown();
// One built-in: signature, result, doc line, and a parameter table.
std::string builtin_text(const BuiltinSpec& b);
// Every built-in, one line each, grouped by category.
std::string builtin_list_text();

}  // namespace strata::lang
