// A TOML value as a message quotes it: one line, short, printable. Written here instead of
// toml++'s toml_formatter, whose column count casts log10(|v|) to size_t (undefined behaviour
// for |v| < 1, inf and nan: found by fuzz_scenario, regression input
// fuzz/corpus/scenario/crash-toml-formatter-*.toml).
#pragma once

#include <toml++/toml.h>

#include <cstddef>
#include <string>

namespace sinsalign::io {

/// `n` as written in TOML (tables as "{...}", strings double-quoted), at most `max` characters
/// (printable()); long arrays are cut with "...".
std::string show_toml_value(const toml::node& n, std::size_t max = 60);

}  // namespace sinsalign::io
