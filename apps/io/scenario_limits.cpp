#include "io/scenario_limits.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "io/errors.hpp"

namespace sinsalign::io {

namespace {

bool bare_key_char(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '+' || c == ':';
}

std::string shortest(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

}  // namespace

void check_toml_limits(std::string_view text, const std::string& source) {
    if (text.size() > kMaxScenarioBytes)
        throw InputError(source + ": " + std::to_string(text.size()) + " bytes: larger than " +
                         std::to_string(kMaxScenarioBytes) + " bytes; a scenario file is a few kB");
    long line = 1;
    int depth = 0;
    char open[kMaxTomlNesting] = {};  // the open brackets and braces, innermost last
    int dots = 0;                     // dots in the current chain of key parts
    bool after_part = false;          // the last significant token was a key part (bare or quoted)
    const std::size_t n = text.size();
    const auto fail = [&](const std::string& what) {
        throw InputError(source + ":" + std::to_string(line) + ": " + what);
    };
    const auto part = [&]() { after_part = true; };
    const auto non_ascii = [&](std::size_t at) {
        return static_cast<unsigned char>(text[at]) >= 0x80;
    };
    const auto refuse_non_ascii = [&]() {
        fail(
            "a non-ASCII character outside a # comment; a scenario file has non-ASCII text "
            "only in comments (keys and values are ASCII)");
    };
    const auto reset = [&]() {
        dots = 0;
        after_part = false;
    };
    // TOML allows no control character but tab (and the newline, CR LF) anywhere, comments and
    // strings included; toml++ 3.3 asserts on some of them after a date's 'T' (fuzz_scenario).
    const auto refuse_control = [&](std::size_t at) {
        const auto u = static_cast<unsigned char>(text[at]);
        if ((u < 0x20 && u != '\t' && u != '\n' && u != '\r') || u == 0x7F) {
            char code[8];
            std::snprintf(code, sizeof code, "0x%02X", u);
            fail(std::string("a control character (") + code +
                 "); a scenario file holds printable ASCII, tabs and newlines");
        }
    };

    const std::size_t start = text.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // a BOM
    bool line_start = true;  // only spaces and tabs since the last newline
    for (std::size_t i = start; i < n; ++i) {
        const char c = text[i];
        const bool at_line_start = line_start;
        line_start = c == '\n' || ((c == ' ' || c == '\t') && line_start);
        if (c == '[' && at_line_start && depth == 0) {
            // A table header must name a key: toml++ 3.3 asserts this instead of checking it
            // ("[,]" is __builtin_assume(false) in a release build; a fuzz_scenario finding).
            std::size_t j = i + 1;
            if (j < n && text[j] == '[') ++j;
            while (j < n && (text[j] == ' ' || text[j] == '\t')) ++j;
            const char k = j < n ? text[j] : '\n';
            const bool key_char = (k >= 'A' && k <= 'Z') || (k >= 'a' && k <= 'z') ||
                                  (k >= '0' && k <= '9') || k == '_' || k == '-';
            if (!key_char && k != '"' && k != '\'' && k != ']')
                fail("a table header '[' not followed by a key; expected [table]");
        }
        if (c == '\n') {
            ++line;
            reset();
        } else if (c == '#') {
            while (i + 1 < n && text[i + 1] != '\n') ++i;
        } else if (c == '"' || c == '\'') {
            const bool basic = c == '"';
            const bool multi = i + 2 < n && text[i + 1] == c && text[i + 2] == c;
            if (multi) {
                i += 3;
                for (; i < n; ++i) {
                    if (text[i] == '\n') ++line;
                    if (non_ascii(i)) refuse_non_ascii();
                    if (basic && text[i] == '\\') {
                        if (i + 1 < n && text[i + 1] == '\n') ++line;
                        ++i;
                        continue;
                    }
                    if (text[i] == c && i + 2 < n && text[i + 1] == c && text[i + 2] == c) {
                        i += 2;
                        // up to two more quotes belong to the string: the last three close it
                        for (int extra = 0; extra < 2 && i + 1 < n && text[i + 1] == c; ++extra)
                            ++i;
                        break;
                    }
                }
            } else {
                for (++i; i < n && text[i] != c && text[i] != '\n'; ++i) {
                    if (non_ascii(i)) refuse_non_ascii();
                    if (basic && text[i] == '\\' && i + 1 < n && text[i + 1] != '\n') {
                        ++i;
                        if (non_ascii(i)) refuse_non_ascii();
                    }
                }
                if (i < n && text[i] == '\n') {  // unterminated: the parser stops here
                    ++line;
                    reset();
                    continue;
                }
            }
            part();
        } else if (c == '[' || c == '{') {
            reset();
            if (depth >= kMaxTomlNesting)
                fail("more than " + std::to_string(kMaxTomlNesting) +
                     " brackets or braces open at once; a scenario file needs 1");
            open[depth++] = c;
        } else if (c == ']' || c == '}') {
            reset();
            // A closer must match the innermost opener: toml++ 3.3 asserts (a release build
            // assumes) that a value inside an array does not start with '}' ("[1, [}", a
            // fuzz_scenario finding).
            if (depth > 0 && open[depth - 1] != (c == ']' ? '[' : '{'))
                fail(std::string("a '") + c + "' closes a '" + open[depth - 1] +
                     "'; brackets and braces must pair");
            if (depth > 0) --depth;
        } else if (c == '.') {
            if (after_part && ++dots >= kMaxTomlKeyParts)
                fail("a dotted key of more than " + std::to_string(kMaxTomlKeyParts) +
                     " parts; a scenario file needs at most 2 (table.key)");
            after_part = false;
        } else if (c == ':' || (c >= '0' && c <= '9' && i + 4 < n && !after_part &&
                                (i == 0 || !bare_key_char(text[i - 1])) &&
                                std::all_of(text.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                                            text.begin() + static_cast<std::ptrdiff_t>(i) + 4,
                                            [](char d) { return d >= '0' && d <= '9'; }) &&
                                text[i + 4] == '-')) {
            // A date or a time (1979-05-27, 07:32:00): no scenario value is one, and toml++ 3.3
            // asserts instead of checking a malformed time ("1979-05-27Tx7:32", a
            // __builtin_assume in a release build; fuzz_scenario).
            fail(
                "a date or time value outside quotes; a scenario file has none (numbers, "
                "strings, booleans and arrays of numbers only)");
        } else if (bare_key_char(c)) {
            part();
        } else if (non_ascii(i)) {
            refuse_non_ascii();
        } else if (c != ' ' && c != '\t' && c != '\r') {
            reset();
        }
    }
    line = 1;
    for (std::size_t i = 0; i < n; ++i) {
        if (text[i] == '\n') ++line;
        refuse_control(i);
    }
}

std::string read_scenario_text(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
        throw InputError(path + ": cannot open file (it is a directory)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open file (" + std::strerror(errno) + ")");
    std::string text;
    char buf[1 << 16];
    while (in && text.size() <= kMaxScenarioBytes) {
        in.read(buf, sizeof buf);
        text.append(buf, static_cast<std::size_t>(in.gcount()));
    }
    if (in.bad()) throw InputError(path + ": cannot read file");
    if (text.size() > kMaxScenarioBytes)
        throw InputError(path + ": larger than " + std::to_string(kMaxScenarioBytes) +
                         " bytes; a scenario file is a few kB");
    return text;
}

std::vector<Violation> attribute_defaults(std::vector<Violation> violations,
                                          const std::map<std::string, long>& key_lines,
                                          const Scenario& s) {
    const auto written = [&](const std::string& k) { return key_lines.count(k) > 0; };
    if (written("observer.start_s")) return violations;  // nothing was derived
    const auto derived = [&](const Violation& v) {
        return (v.key == "observer.start_s" || v.key == "observer.coarse_from_s" ||
                v.key == "observer.filter_start_s") &&
               !written(v.key);
    };
    const auto first = std::find_if(violations.begin(), violations.end(), derived);
    if (first == violations.end()) return violations;
    const bool average_blamed =
        std::any_of(violations.begin(), violations.end(),
                    [](const Violation& v) { return v.key == "timing.average_from_s"; });
    std::vector<Violation> out;
    bool placed = average_blamed;  // its own violation already explains the derived ones
    for (auto& v : violations) {
        if (!derived(v)) {
            out.push_back(std::move(v));
        } else if (!placed) {
            out.push_back({"timing.average_from_s", shortest(s.timing.average_from_s),
                           "must be > 0 (s) when [observer] start_s is not given: the observers "
                           "then start at 0.4 * average_from_s (observer.start_s, and "
                           "coarse_from_s, filter_start_s at 1/30 of that), before the "
                           "averaging window"});
            placed = true;
        }
    }
    return out;
}

}  // namespace sinsalign::io
