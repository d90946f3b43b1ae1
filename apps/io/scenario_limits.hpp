// Bounds on a scenario file, checked before its text reaches the TOML parser (toml++ recurses
// once per level of nesting: a header with 100,000 dotted parts overflowed the stack), and the
// attribution of violations to the keys the user wrote.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "sinsalign/sim/scenario.hpp"

namespace sinsalign::io {

/// A scenario file is a few kB; anything above this is refused unread.
inline constexpr std::size_t kMaxScenarioBytes = std::size_t{1} << 20;  // 1 MiB
/// Most brackets and braces open at once ([[a]] = 2; a scenario needs 1).
inline constexpr int kMaxTomlNesting = 16;
/// Most parts of one dotted key (a.b.c = 3; a scenario needs 2).
inline constexpr int kMaxTomlKeyParts = 16;
/// Keys longer than this get no "did you mean" (the search is quadratic in the length).
inline constexpr std::size_t kMaxSuggestedKey = 64;

/// Throws InputError "source:line: ..." when the text is larger than kMaxScenarioBytes, nests
/// brackets/braces or dotted keys deeper than the limits above, or has a non-ASCII character
/// outside a # comment (a leading BOM passes). The last rule keeps toml++ 3.3's undefined
/// behaviour away: its is_non_ascii_horizontal_whitespace() reaches __builtin_unreachable() for
/// most non-ASCII code points met in a key, in whitespace or after a backslash (found by
/// fuzz_scenario; fuzz/corpus/scenario/crash-toml-unreachable-*.toml). It also refuses an ASCII
/// control character other than tab, LF and CR (TOML allows none) and a date or time outside
/// quotes (no scenario value is one; toml++ 3.3 asserts on a malformed time after a date's 'T':
/// crash-toml-time-assert-*.toml). A lexer that knows TOML's four string forms and comments; it
/// never recurses.
void check_toml_limits(std::string_view text, const std::string& source);

/// The text of a scenario file, at most kMaxScenarioBytes (a device such as /dev/zero is read
/// no further). Throws InputError "path: cannot open file (reason)", "...: too large", ...
std::string read_scenario_text(const std::string& path);

/// Violations of observer time-line defaults that were derived from timing.average_from_s
/// (observer.start_s not written: start_s = 0.4 · average_from_s, coarse_from_s and
/// filter_start_s = start_s / 30) are reported as one violation of timing.average_from_s, the
/// key the user wrote, instead of blaming values the user never wrote. Others pass unchanged.
std::vector<Violation> attribute_defaults(std::vector<Violation> violations,
                                          const std::map<std::string, long>& key_lines,
                                          const Scenario& s);

}  // namespace sinsalign::io
