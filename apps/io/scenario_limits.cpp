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

/// The scan of check_toml_limits over the text, the line counted for the messages: a pass over
/// its structure (strings, comments, brackets, dotted keys, dates), then one for control
/// characters.
class TomlLimitScan {
  public:
    TomlLimitScan(std::string_view text, const std::string& source)
        : text_(text), n_(text.size()), source_(source) {}

    void structure() {
        const std::size_t start = text_.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // a BOM
        bool line_start = true;  // only spaces and tabs since the last newline
        for (std::size_t i = start; i < n_; ++i) {
            const char c = text_[i];
            const bool at_line_start = line_start;
            line_start = c == '\n' || ((c == ' ' || c == '\t') && line_start);
            if (c == '[' && at_line_start && depth_ == 0) check_header(i);
            step(i, c);
        }
    }

    // TOML allows no control character but tab (and the newline, CR LF) anywhere, comments and
    // strings included; toml++ 3.3 asserts on some of them after a date's 'T' (fuzz_scenario).
    void controls() {
        line_ = 1;
        for (std::size_t i = 0; i < n_; ++i) {
            if (text_[i] == '\n') ++line_;
            const auto u = static_cast<unsigned char>(text_[i]);
            if ((u < 0x20 && u != '\t' && u != '\n' && u != '\r') || u == 0x7F) {
                char code[8];
                std::snprintf(code, sizeof code, "0x%02X", u);
                fail(std::string("a control character (") + code +
                     "); a scenario file holds printable ASCII, tabs and newlines");
            }
        }
    }

  private:
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(source_ + ":" + std::to_string(line_) + ": " + what);
    }
    bool non_ascii(std::size_t at) const { return static_cast<unsigned char>(text_[at]) >= 0x80; }
    [[noreturn]] void refuse_non_ascii() const {
        fail(
            "a non-ASCII character outside a # comment; a scenario file has non-ASCII text "
            "only in comments (keys and values are ASCII)");
    }
    void reset() {
        dots_ = 0;
        after_part_ = false;
    }

    // A table header must name a key: toml++ 3.3 asserts this instead of checking it ("[,]" is
    // __builtin_assume(false) in a release build; a fuzz_scenario finding).
    void check_header(std::size_t i) const {
        std::size_t j = i + 1;
        if (j < n_ && text_[j] == '[') ++j;
        while (j < n_ && (text_[j] == ' ' || text_[j] == '\t')) ++j;
        const char k = j < n_ ? text_[j] : '\n';
        const bool key_char = (k >= 'A' && k <= 'Z') || (k >= 'a' && k <= 'z') ||
                              (k >= '0' && k <= '9') || k == '_' || k == '-';
        if (!key_char && k != '"' && k != '\'' && k != ']')
            fail("a table header '[' not followed by a key; expected [table]");
    }

    /// One significant character at i (i moves past what it starts: a comment, a string).
    void step(std::size_t& i, char c) {
        if (c == '\n') {
            ++line_;
            reset();
        } else if (c == '#') {
            while (i + 1 < n_ && text_[i + 1] != '\n') ++i;
        } else if (c == '"' || c == '\'') {
            if (quoted(i, c)) after_part_ = true;
        } else if (c == '[' || c == '{') {
            open_bracket(c);
        } else if (c == ']' || c == '}') {
            close_bracket(c);
        } else if (c == '.') {
            if (after_part_ && ++dots_ >= kMaxTomlKeyParts)
                fail("a dotted key of more than " + std::to_string(kMaxTomlKeyParts) +
                     " parts; a scenario file needs at most 2 (table.key)");
            after_part_ = false;
        } else if (c == ':' || starts_date(i, c)) {
            // A date or a time (1979-05-27, 07:32:00): no scenario value is one, and toml++ 3.3
            // asserts instead of checking a malformed time ("1979-05-27Tx7:32", a
            // __builtin_assume in a release build; fuzz_scenario).
            fail(
                "a date or time value outside quotes; a scenario file has none (numbers, "
                "strings, booleans and arrays of numbers only)");
        } else if (bare_key_char(c)) {
            after_part_ = true;
        } else if (non_ascii(i)) {
            refuse_non_ascii();
        } else if (c != ' ' && c != '\t' && c != '\r') {
            reset();
        }
    }

    bool starts_date(std::size_t i, char c) const {
        return c >= '0' && c <= '9' && i + 4 < n_ && !after_part_ &&
               (i == 0 || !bare_key_char(text_[i - 1])) &&
               std::all_of(text_.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                           text_.begin() + static_cast<std::ptrdiff_t>(i) + 4,
                           [](char d) { return d >= '0' && d <= '9'; }) &&
               text_[i + 4] == '-';
    }

    /// The string opening at i with quote c; i ends on its closing quote. False when a one-line
    /// string is not closed on its line (the parser stops there).
    bool quoted(std::size_t& i, char c) {
        const bool basic = c == '"';
        if (i + 2 < n_ && text_[i + 1] == c && text_[i + 2] == c) {
            multiline(i, c, basic);
            return true;
        }
        for (++i; i < n_ && text_[i] != c && text_[i] != '\n'; ++i) {
            if (non_ascii(i)) refuse_non_ascii();
            if (basic && text_[i] == '\\' && i + 1 < n_ && text_[i + 1] != '\n') {
                ++i;
                if (non_ascii(i)) refuse_non_ascii();
            }
        }
        if (i < n_ && text_[i] == '\n') {  // unterminated: the parser stops here
            ++line_;
            reset();
            return false;
        }
        return true;
    }

    void multiline(std::size_t& i, char c, bool basic) {
        i += 3;
        for (; i < n_; ++i) {
            if (text_[i] == '\n') ++line_;
            if (non_ascii(i)) refuse_non_ascii();
            if (basic && text_[i] == '\\') {
                if (i + 1 < n_ && text_[i + 1] == '\n') ++line_;
                ++i;
                continue;
            }
            if (text_[i] == c && i + 2 < n_ && text_[i + 1] == c && text_[i + 2] == c) {
                i += 2;
                // up to two more quotes belong to the string: the last three close it
                for (int extra = 0; extra < 2 && i + 1 < n_ && text_[i + 1] == c; ++extra) ++i;
                break;
            }
        }
    }

    void open_bracket(char c) {
        reset();
        if (depth_ >= kMaxTomlNesting)
            fail("more than " + std::to_string(kMaxTomlNesting) +
                 " brackets or braces open at once; a scenario file needs 1");
        open_[depth_++] = c;
    }

    // A closer must match the innermost opener: toml++ 3.3 asserts (a release build assumes)
    // that a value inside an array does not start with '}' ("[1, [}", a fuzz_scenario finding).
    void close_bracket(char c) {
        reset();
        if (depth_ > 0 && open_[depth_ - 1] != (c == ']' ? '[' : '{'))
            fail(std::string("a '") + c + "' closes a '" + open_[depth_ - 1] +
                 "'; brackets and braces must pair");
        if (depth_ > 0) --depth_;
    }

    std::string_view text_;
    std::size_t n_;
    const std::string& source_;
    long line_ = 1;
    int depth_ = 0;
    char open_[kMaxTomlNesting] = {};  // the open brackets and braces, innermost last
    int dots_ = 0;                     // dots in the current chain of key parts
    bool after_part_ = false;          // the last significant token was a key part (bare or quoted)
};

}  // namespace

void check_toml_limits(std::string_view text, const std::string& source) {
    if (text.size() > kMaxScenarioBytes)
        throw InputError(source + ": " + std::to_string(text.size()) + " bytes: larger than " +
                         std::to_string(kMaxScenarioBytes) + " bytes; a scenario file is a few kB");
    TomlLimitScan scan(text, source);
    scan.structure();
    scan.controls();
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
