// The JSON of a log's checks (docs/raw_log.md "Checks"): the key `log_checks` of `align --data`.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>

#include "io/sensor_log.hpp"

namespace sinsalign::io {

/// {format, metadata, time stamps, means, physics, motion thresholds and samples, findings,
/// analytic_of_means}. Angles in deg and arcsec, rates in deg/h, forces in m/s².
nlohmann::ordered_json log_checks_json(const Scenario& s, const LogReport& report);

/// `log_window`: {from_s, to_s (the log's time stamps of the first and last rows used), rows,
/// chosen: "auto" | "given" | "whole"}.
nlohmann::ordered_json log_window_json(const LogWindowReport& w);
/// "log window (auto): rows 103001-152000 of the log, 1030.01 s to 1520 s (49000 rows, 490 s)".
void print_log_window(std::ostream& os, const LogWindowReport& w);

}  // namespace sinsalign::io
