// Reports of a Monte Carlo campaign (issue 6): the summary JSON, one CSV row per run and a text
// table. Units at this edge: arcmin, °/h, m/s², as in the scenario files. Keys: docs/montecarlo.md.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::io {

/// The error names of the JSON and CSV, in the order of McErrorIndex, with their units.
inline constexpr const char* kMcErrorNames[kMcErrorCount] = {"alpha_x_arcmin", "alpha_y_arcmin",
                                                             "alpha_z_arcmin", "eps3_x_degph",
                                                             "eps3_y_degph",   "delta_ay0_mps2"};

/// Factor from SI (rad, rad/s, m/s²) to the unit of error i.
double mc_error_unit(int i) noexcept;

/// The errors in engineers' terms (docs/cli.md): heading, pitch, roll of the body in NED,
/// estimate minus truth, arcmin.
inline constexpr const char* kNedErrorNames[3] = {"heading_arcmin", "pitch_arcmin", "roll_arcmin"};
/// Run r's errors in (yaw, pitch, roll), rad, each wrapped: the estimate α̂ = α(0) + error
/// against the run's drawn α(0), both turned into NED at the site.
Vec3 mc_ned_errors(const Site& site, const McRun& r, bool analytic);
/// Their statistics over the runs, in index order.
std::array<ErrorStats, 3> ned_error_statistics(const Site& site, const std::vector<McRun>& runs,
                                               bool analytic);

/// The summary: runs, seed, the spreads and random errors in the file's units, `errors`
/// (filter) and `analytic_errors` as {mean, std, rms, max_abs}, `predicted_std` (total) with its
/// parts `predicted_std_dispersion` and `predicted_std_random`, `predicted_mean` (the nominal
/// analytic error), `std_ratio` (sample std / predicted std; null where nothing is predicted),
/// and the noise-equivalent times of the chain. Nothing in it depends on the thread count or
/// the wall time.
nlohmann::ordered_json montecarlo_json(const Scenario& s, const Campaign& c);

/// One row per run, in index order: index, stream seed, the drawn values, the filter's errors
/// and the analytic errors (prefixed `analytic_`).
/// With a site, the heading, pitch, roll errors follow (`heading_arcmin`, ...,
/// `analytic_heading_arcmin`, ...).
void write_montecarlo_csv(std::ostream& os, const Campaign& c, const Site* site = nullptr);

/// A text table: per error the mean and std of the filter and the analytic solution, the
/// predicted std and the ratio.
void print_montecarlo_table(std::ostream& os, const Campaign& c, const Site* site = nullptr);

}  // namespace sinsalign::io
