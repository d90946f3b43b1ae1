// tests/support: small text helpers of the command-line tests (one copy for every test file):
// writing a file, editing a scenario's text, and the one-line error contract of the command.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "cli.hpp"

namespace sinsalign::testing {

/// Writes `text` to `path` (replacing it).
inline void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}

/// `s` with the first `from` replaced by `to` (a test failure when there is none).
inline std::string replace(std::string s, const std::string& from, const std::string& to) {
    const auto pos = s.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos != std::string::npos) s.replace(pos, from.size(), to);
    return s;
}

/// A file of the source tree.
inline std::string source_file(const std::string& rel) {
    return std::string(SINSALIGN_SOURCE_DIR) + "/" + rel;
}

/// `base` (default: scenarios/seed.toml) cut to a one-minute run: quick to align.
inline std::string short_seed(
    const std::string& base = read_text(source_file("scenarios/seed.toml"))) {
    return replace(replace(base, "duration_s = 600.0", "duration_s = 60.0"),
                   "average_from_s = 450.0", "average_from_s = 45.0");
}

inline bool no_control_bytes(const std::string& s) {
    for (unsigned char c : s)
        if (c < 0x20 || c == 0x7f) return false;
    return true;
}

/// The one-line contract: exit 2, "sinsalign: error: ...\n", nothing else, no control bytes.
inline ::testing::AssertionResult one_line_error(const CliRun& r) {
    if (r.status != 2)
        return ::testing::AssertionFailure() << "status " << r.status << ": " << r.err;
    if (r.err.rfind("sinsalign: error: ", 0) != 0)
        return ::testing::AssertionFailure() << "no prefix: " << r.err;
    if (std::count(r.err.begin(), r.err.end(), '\n') != 1 || r.err.back() != '\n')
        return ::testing::AssertionFailure() << "not one line: " << r.err;
    if (!no_control_bytes(r.err.substr(0, r.err.size() - 1)))
        return ::testing::AssertionFailure() << "control bytes: " << r.err;
    return ::testing::AssertionSuccess();
}

}  // namespace sinsalign::testing
