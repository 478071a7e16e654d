// Small pieces the binding layer shares: a located error, and a guard that
// turns a runtime failure into one at the script position that caused it.
#pragma once
#include <cstdio>
#include <string>
#include <utility>

#include "lang/description.h"
#include "runtime/errors.h"
#include "runtime/native_call.h"

namespace strata::cli {

struct BindError {
    BindError(lang::SourceRange r, std::string m, int c, std::string h = {})
        : range(r), message(std::move(m)), code(c), hint(std::move(h)) {}
    lang::SourceRange range;
    std::string message;
    int code;          // sysexits
    std::string hint;  // printed as a note
};

// sysexits code for a runtime error kind.
inline int exit_code_for_kind(ErrorKind kind) {
    switch (kind) {
    case ErrorKind::BadInput:
    case ErrorKind::Resource: return 65;
    case ErrorKind::MissingInput: return 66;
    case ErrorKind::CannotCreate: return 73;
    case ErrorKind::Io: return 74;
    case ErrorKind::Internal: return 70;
    }
    return 70;
}

// Runs f(); a RuntimeError becomes a BindError located at `range`.
template <class F>
auto guarded(const lang::SourceRange& range, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const NativeCallError&) {
        throw;  // located at the C++ function by the run's handler
    } catch (const RuntimeError& e) {
        throw BindError(range, e.what(), exit_code_for_kind(e.kind()));
    }
}

inline const lang::Node* as_node(const lang::DValue& v) {
    auto* p = std::get_if<lang::NodePtr>(&v.data);
    return p ? p->get() : nullptr;
}

// The node a value holds; a value of another kind here is an evaluator bug.
inline const lang::Node& require_node(const lang::DValue& v, const char* what) {
    const lang::Node* n = as_node(v);
    if (!n) throw BindError(v.range, std::string("internal error: expected a ") + what + " node", 70);
    return *n;
}

// Where to report a problem with `value`: where it was written, or (for a
// default) the call it belongs to.
inline lang::SourceRange where(const lang::DValue& value, const lang::Node& owner) {
    return value.range.valid() ? value.range : owner.range;
}

inline void report_note(const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); }

}  // namespace strata::cli
