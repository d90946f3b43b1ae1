#include "io/toml_show.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

#include "io/errors.hpp"

namespace sinsalign::io {

namespace {

void append(std::string& out, const toml::node& n, std::size_t budget) {
    if (out.size() > budget) return;
    if (const auto* a = n.as_array()) {
        out += '[';
        bool first = true;
        for (const auto& e : *a) {
            if (!first) out += ", ";
            first = false;
            if (out.size() > budget) {
                out += "...";
                break;
            }
            append(out, e, budget);  // depth bounded by check_toml_limits()
        }
        out += ']';
    } else if (n.is_table()) {
        out += "{...}";
    } else if (const auto* i = n.as_integer()) {
        out += std::to_string(i->get());
    } else if (const auto* f = n.as_floating_point()) {
        const double v = f->get();
        if (std::isnan(v)) {
            out += "nan";
        } else if (std::isinf(v)) {
            out += v > 0 ? "inf" : "-inf";
        } else {
            char buf[32];
            const auto r = std::to_chars(buf, buf + sizeof buf, v);
            std::string s(buf, r.ptr);
            if (s.find_first_of(".e") == std::string::npos) s += ".0";
            out += s;
        }
    } else if (const auto* b = n.as_boolean()) {
        out += b->get() ? "true" : "false";
    } else if (const auto* s = n.as_string()) {
        out += '"';
        for (const char c : s->get()) {
            if (c == '"' || c == '\\') out += '\\';
            out += c;
            if (out.size() > budget) break;
        }
        out += '"';
    } else {  // dates and times: digits only
        std::ostringstream os;
        if (const auto* d = n.as_date()) os << *d;
        if (const auto* t = n.as_time()) os << *t;
        if (const auto* dt = n.as_date_time()) os << *dt;
        out += os.str();
    }
}

}  // namespace

std::string show_toml_value(const toml::node& n, std::size_t max) {
    std::string out;
    append(out, n, 4 * max + 64);
    return printable(out, max);
}

}  // namespace sinsalign::io
