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

/// The heading, pitch, roll statistics of the filter and the analytic solution.
struct McNedStats {
    std::array<ErrorStats, 3> filter{};
    std::array<ErrorStats, 3> analytic{};
};

/// What a campaign that does not keep its runs (CampaignOptions::keep_runs false, the CLI's
/// montecarlo; issue 21, F4) needs of every run for its report: given each run in index order
/// (CampaignOptions::sink), it writes the run's CSV row to every stream (the header at
/// construction) and keeps the columns of the NED statistics, so that the summary, the table
/// and the CSV equal, byte for byte, those made from Campaign::results.
class McRunStream {
  public:
    McRunStream(const Site& site, std::vector<std::ostream*> csv);
    void operator()(const McRun& r);
    /// ned_error_statistics of the runs given so far (both solutions).
    McNedStats ned_statistics();

  private:
    Site site_;
    std::vector<std::ostream*> csv_;
    SampleColumns ned_;  ///< filter heading, pitch, roll, then the analytic ones
};

/// The summary: runs, seed, the spreads and random errors in the file's units, `errors`
/// (filter) and `analytic_errors` as {mean, std, rms, max_abs}, `predicted_std` (total) with its
/// parts `predicted_std_dispersion` and `predicted_std_random`, `predicted_mean` (the nominal
/// analytic error), `std_ratio` (sample std / predicted std; null where nothing is predicted),
/// and the noise-equivalent times of the chain. Nothing in it depends on the thread count or
/// the wall time.
/// `ned`: the NED statistics when the campaign kept no runs (McRunStream); null: from c.results.
nlohmann::ordered_json montecarlo_json(const Scenario& s, const Campaign& c,
                                       const McNedStats* ned = nullptr);

/// One row per run, in index order: index, stream seed, the drawn values, the filter's errors
/// and the analytic errors (prefixed `analytic_`).
/// With a site, the heading, pitch, roll errors follow (`heading_arcmin`, ...,
/// `analytic_heading_arcmin`, ...).
void write_montecarlo_csv(std::ostream& os, const Campaign& c, const Site* site = nullptr);
/// Its header line, and one run's row (`ned`: the run's mc_ned_errors, filter then analytic,
/// or null without a site).
void write_montecarlo_csv_header(std::ostream& os, bool with_ned);
void write_montecarlo_csv_row(std::ostream& os, const McRun& r, const Vec3* ned);

/// A text table: per error the mean and std of the filter and the analytic solution, the
/// predicted std and the ratio.
/// `ned` as for montecarlo_json.
void print_montecarlo_table(std::ostream& os, const Campaign& c, const Site* site = nullptr,
                            const McNedStats* ned = nullptr);

}  // namespace sinsalign::io
