#include "lang/description_util.h"

#include <sstream>

namespace strata::lang {

bool structurally_equal(const DValue& a, const DValue& b) {
    if (a.type != b.type || a.data.index() != b.data.index()) return false;
    if (auto* na = std::get_if<NodePtr>(&a.data)) {
        const NodePtr& nb = std::get<NodePtr>(b.data);
        if (!*na || !nb) return !*na && !nb;
        return structurally_equal(**na, *nb);
    }
    if (auto* la = std::get_if<DList>(&a.data)) {
        const DList& lb = std::get<DList>(b.data);
        if (la->size() != lb.size()) return false;
        for (std::size_t i = 0; i < la->size(); ++i)
            if (!structurally_equal((*la)[i], lb[i])) return false;
        return true;
    }
    if (auto* fa = std::get_if<CppFunctionRef>(&a.data)) {
        auto& fb = std::get<CppFunctionRef>(b.data);
        return fa->name == fb.name && fa->signature == fb.signature;
    }
    if (std::holds_alternative<std::monostate>(a.data)) return true;
    if (auto* x = std::get_if<long long>(&a.data)) return *x == std::get<long long>(b.data);
    if (auto* x = std::get_if<double>(&a.data)) return *x == std::get<double>(b.data);
    if (auto* x = std::get_if<std::string>(&a.data)) return *x == std::get<std::string>(b.data);
    return std::get<std::array<double, 3>>(a.data) == std::get<std::array<double, 3>>(b.data);
}

bool structurally_equal(const Node& a, const Node& b) {
    if (a.builtin != b.builtin || a.type != b.type || a.args.size() != b.args.size()) return false;
    for (auto ia = a.args.begin(), ib = b.args.begin(); ia != a.args.end(); ++ia, ++ib)
        if (ia->first != ib->first || !structurally_equal(ia->second, ib->second)) return false;
    return true;
}

std::string to_text(const DValue& v) {
    std::ostringstream o;
    if (auto* n = std::get_if<NodePtr>(&v.data)) {
        o << (*n ? to_text(**n) : "null");
    } else if (auto* l = std::get_if<DList>(&v.data)) {
        o << "[";
        for (std::size_t i = 0; i < l->size(); ++i) o << (i ? " " : "") << to_text((*l)[i]);
        o << "]";
    } else if (auto* f = std::get_if<CppFunctionRef>(&v.data)) {
        o << "c++:" << f->name;
    } else if (std::holds_alternative<std::monostate>(v.data)) {
        o << type_name(v.type) << ":-";
    } else if (auto* i = std::get_if<long long>(&v.data)) {
        o << *i;
    } else if (auto* d = std::get_if<double>(&v.data)) {
        o << *d;
    } else if (auto* s = std::get_if<std::string>(&v.data)) {
        o << '"' << *s << '"';
    } else {
        auto& a = std::get<std::array<double, 3>>(v.data);
        o << "{" << a[0] << " " << a[1] << " " << a[2] << "}";
    }
    return o.str();
}

std::string to_text(const Node& n) {
    std::string s = n.builtin + "{";
    bool first = true;
    for (auto& [k, v] : n.args) {
        s += (first ? "" : " ") + k + "=" + to_text(v);
        first = false;
    }
    return s + "}";
}

}  // namespace strata::lang
