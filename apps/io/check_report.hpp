// `check FILE`'s report (issue 24): what the CLI prints for a valid scenario and the Python
// module's check() returns.
#pragma once

#include <string>
#include <vector>

#include "sinsalign/sim/scenario.hpp"

namespace sinsalign::io {

/// "latitude ... deg, azimuth ... deg; ... s at T = ..., T1 = ..., averaging from ... s; ...":
/// the scenario in one line (site, timing, truth or none, dispersion, random errors, flight).
std::string check_summary(const Scenario& s);

/// The physical set-up in plain words, one line each (indented by two spaces): the site's
/// latitude, gravity and Earth rate; for a simulation the rocket axis, what the given biases
/// leave ((20), (26)) and the spreads of [dispersion]; the white noise's information bound.
std::vector<std::string> check_set_up_lines(const Scenario& s);

}  // namespace sinsalign::io
