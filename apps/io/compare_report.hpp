// The report of `sinsalign compare`: every method's estimate on the same pulses, the analytic
// limit and the information bound, as JSON, a table and a CSV of the errors against time.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>

#include "sinsalign/estimator/information_bound.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::io {

/// JSON: `methods.<name>` with the keys of `filter` in `align` (alpha_arcmin, eps3_degph,
/// delta_ay0_mps2, quaternion, minus_analytic, minus_truth) and sigma_* where the method has a
/// covariance; `analytic_limit`; `information_bound` (docs/cli.md).
nlohmann::ordered_json comparison_json(const Scenario& s, const ComparisonRun& c);

/// The side-by-side table: one row per method, errors against the truth in arcmin, °/h, m/s².
void print_comparison(std::ostream& os, const Scenario& s, const ComparisonRun& c);

/// One row per 20 Hz step: for each method the current estimate minus the truth (the running
/// mean once averaging has started, else the smoothed or last estimate).
void write_comparison_csv(std::ostream& os, const Scenario& s, const ComparisonRun& c);

/// The information bound for the scenario's white noise over its whole record.
InformationBound scenario_bound(const Scenario& s);

}  // namespace sinsalign::io
