// The JSON of a log's checks (docs/raw_log.md "Checks"): the key `log_checks` of `align --data`.
#pragma once

#include <nlohmann/json.hpp>

#include "io/sensor_log.hpp"

namespace sinsalign::io {

/// {format, metadata, time stamps, means, physics, motion thresholds and samples, findings,
/// analytic_of_means}. Angles in deg and arcsec, rates in deg/h, forces in m/s².
nlohmann::ordered_json log_checks_json(const Scenario& s, const LogReport& report);

}  // namespace sinsalign::io
