#include "io/errors.hpp"

#include <cstdint>

namespace sinsalign::io {

namespace {

/// Length of the valid UTF-8 sequence at s[i] (1-4) and its code point; 0 if not valid.
std::size_t utf8_sequence(std::string_view s, std::size_t i, std::uint32_t& cp) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char b0 = byte(i);
    std::size_t n = 0;
    std::uint32_t min = 0;
    if (b0 < 0x80) {
        cp = b0;
        return 1;
    } else if (b0 >= 0xC2 && b0 <= 0xDF) {
        n = 2, cp = b0 & 0x1Fu, min = 0x80;
    } else if (b0 >= 0xE0 && b0 <= 0xEF) {
        n = 3, cp = b0 & 0x0Fu, min = 0x800;
    } else if (b0 >= 0xF0 && b0 <= 0xF4) {
        n = 4, cp = b0 & 0x07u, min = 0x10000;
    } else {
        return 0;
    }
    if (i + n > s.size()) return 0;
    for (std::size_t k = 1; k < n; ++k) {
        const unsigned char b = byte(i + k);
        if ((b & 0xC0u) != 0x80u) return 0;
        cp = (cp << 6) | (b & 0x3Fu);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
    return n;
}

bool is_control(std::uint32_t cp) {
    return cp < 0x20 || cp == 0x7F || (cp >= 0x80 && cp <= 0x9F) || cp == 0x2028 || cp == 0x2029 ||
           (cp >= 0x202A && cp <= 0x202E) || (cp >= 0x2066 && cp <= 0x2069);
}

void escape_byte(std::string& out, unsigned char b) {
    static constexpr char kHex[] = "0123456789abcdef";
    out += '\\';
    out += 'x';
    out += kHex[b >> 4];
    out += kHex[b & 0xF];
}

}  // namespace

std::string printable(std::string_view text, std::size_t max) {
    // Each "unit" (one character or one \xNN escape) starts at a recorded offset of `out`.
    std::string out;
    out.reserve(text.size() < 4096 ? text.size() : 4096);
    std::vector<std::size_t> starts;
    const bool may_cut = text.size() > max;  // fewer bytes than max: never shortened
    std::size_t units = 0;
    for (std::size_t i = 0; i < text.size();) {
        std::uint32_t cp = 0;
        const std::size_t n = utf8_sequence(text, i, cp);
        if (n == 0) {
            if (may_cut) starts.push_back(out.size());
            escape_byte(out, static_cast<unsigned char>(text[i]));
            ++units;
            ++i;
        } else if (is_control(cp)) {
            for (std::size_t k = 0; k < n; ++k) {
                if (may_cut) starts.push_back(out.size());
                escape_byte(out, static_cast<unsigned char>(text[i + k]));
                ++units;
            }
            i += n;
        } else {
            if (may_cut) starts.push_back(out.size());
            out.append(text.substr(i, n));
            ++units;
            i += n;
        }
    }
    if (units <= max) return out;
    static constexpr std::string_view kEllipsis = "\xE2\x80\xA6";  // …
    if (max == 0) return {};
    const std::size_t keep = max - 1;
    const std::size_t head = (keep + 1) / 2, tail = keep - head;
    std::string s = out.substr(0, starts[head]);
    s.append(kEllipsis);
    if (tail > 0) s.append(out, starts[units - tail], std::string::npos);
    return s;
}

std::string error_line(std::string_view message, std::string_view kind) {
    std::string s = "sinsalign: ";
    s.append(kind);
    s.append(": ");
    s.append(printable(message, kMaxProblemChars * 4));
    return s;
}

}  // namespace sinsalign::io
