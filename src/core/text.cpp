#include "sinsalign/core/text.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace sinsalign {

namespace {

/// The printf conversion of `format` with its precision replaced by ".6" and 'f' by 'g': the
/// flags and the width are kept ("%12.5f" -> "%12.6g").
std::string as_general(const char* format) {
    std::string f(format);
    const auto conv = f.find_last_of("fF");
    if (conv == std::string::npos) return f;
    auto start = f.rfind('%', conv);
    if (start == std::string::npos) return f;
    auto dot = f.find('.', start);
    const std::size_t end_width = dot != std::string::npos && dot < conv ? dot : conv;
    return f.substr(0, end_width) + ".6g" + f.substr(conv + 1);
}

}  // namespace

std::string format_number(const char* format, double value) {
    std::string f = format;
    const bool fixed =
        f.find_last_of("fF") != std::string::npos && f.find_last_of("eEgGaA") == std::string::npos;
    if (fixed && std::isfinite(value) && std::fabs(value) >= 1e15) f = as_general(format);
    const int n = std::snprintf(nullptr, 0, f.c_str(), value);
    if (n <= 0) return std::string();
    std::string out(static_cast<std::size_t>(n) + 1, '\0');
    std::snprintf(out.data(), out.size(), f.c_str(), value);
    out.resize(static_cast<std::size_t>(n));
    return out;
}

}  // namespace sinsalign
