// Scenario files: the TOML contract of docs/scenario.md -> sinsalign::Scenario (SI, radians).
// Strict: every required key must be present, an unknown table or key is an error (a typo never
// falls back to a default), numbers must be finite, vectors exactly three numbers; then the
// physics envelope validate() must hold. Every problem found is reported in one InputError.
#pragma once

#include <string>
#include <string_view>

#include "io/errors.hpp"
#include "sinsalign/estimator/log_checks.hpp"
#include "sinsalign/sim/scenario.hpp"

namespace sinsalign::io {

/// Parses TOML text; source_name (usually the path) prefixes every message.
/// Throws InputError listing every problem (not TOML, missing/unknown/mistyped keys, envelope).
Scenario parse_scenario(std::string_view toml_text, const std::string& source_name);

/// A command that simulates (simulate, montecarlo, fly, align without --data) needs a simulation
/// scenario: throws InputError naming `file` and `command` when `s` is a configuration without
/// truth (has_truth false).
void require_truth(const Scenario& s, const std::string& file, const std::string& command);

/// "table.key" of a key of the schema; std::logic_error when the schema has no such key (the
/// schema table owns every key name: other code asks it instead of spelling one).
std::string scenario_key(std::string_view table, std::string_view key);

/// The log checks' thresholds with the messages naming this file format's keys
/// (site.latitude_deg, timing.t1_s, accel.quantum_mps, ...).
LogCheckThresholds file_log_check_thresholds();

/// Reads and parses a file. Throws InputError, also when the file is missing or unreadable.
Scenario load_scenario(const std::string& path);

}  // namespace sinsalign::io
