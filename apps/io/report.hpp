// Reports of an alignment run: the seed's results table as text, the JSON document and the
// 20 Hz history as CSV. Units at this edge: arcmin, °/h, m/s².
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::io {

/// The reports' units: an angle in rad times kArcmin is in arcmin, a rate in rad/s times kDegph
/// in °/h.
inline constexpr double kArcmin = 1.0 / units::kRadPerArcmin;
inline constexpr double kDegph = 1.0 / units::kRadpsPerDegph;

/// JSON of an alignment (keys in docs/cli.md). `with_filter` adds the time-domain results.
nlohmann::ordered_json alignment_json(const Scenario& s, const AlignmentRun& run, bool with_filter);

/// The seed's results table (section 7) with equation numbers; filter rows when `with_filter`.
void print_table(std::ostream& os, const Scenario& s, const AlignmentRun& run, bool with_filter);

/// The 20 Hz history of every estimate (raw χ, smoothed χ^Φ, running mean m_χ) as CSV.
void write_history_csv(std::ostream& os, const std::vector<HistoryRow>& rows);

/// The 20 Hz filtered sensor outputs of (9) (and the raw rates of (8)) as CSV.
void write_rates_csv(std::ostream& os, const std::vector<HistoryRow>& rows);

/// The version keys every JSON document of the tool starts with: `tool_version` (the CMake
/// project version) and `schema_version` (kSchemaVersion).
inline constexpr int kSchemaVersion = 2;
void add_document_header(nlohmann::ordered_json& j);

/// The attitude in engineers' terms (sinsalign/ned.hpp) of a body turned from the launch frame
/// by q_0_1: `q_ned_body` [w, x, y, z], `euler_ned_deg` {yaw, pitch, roll} and `rocket_axis_deg`
/// {elevation, azimuth, roll}.
nlohmann::ordered_json ned_json(const Site& site, const Quat& q_0_1, const ImuAxes* imu = nullptr);

/// The attitude at hand-over: {t_s, and ned_json's keys} (issue 19).
nlohmann::ordered_json hand_over_json(const Site& site, double t_s, const Quat& q_0_1,
                                      const ImuAxes* imu = nullptr);

/// Adds ned_json's keys to `truth`, `analytic` and `filter` of an alignment document, where
/// those parts are present.
void add_ned_keys(nlohmann::ordered_json& j, const Scenario& s, const AlignmentRun& run);

/// The attitude rows of the text table in engineers' terms (yaw/pitch/roll, rocket axis), in
/// degrees, for the truth, the analytic solution and (with_filter) the filter.
void print_ned_rows(std::ostream& os, const Scenario& s, const AlignmentRun& run, bool with_filter);

/// JSON array [x, y, z] helper.
nlohmann::ordered_json vec_json(const Vec3& v, double scale = 1.0);

/// The covariance behind a result's σ (filter.sigma): the method's own (kalman, i0kf) or the one
/// from the record's measured noise (the observers' chain model, i0's information bound);
/// nullptr when there is neither. `from` says which, in words.
const Eigen::Matrix<double, 6, 6>* sigma_covariance(const AlignmentEstimate& f, std::string* from);
/// filter.sigma: 1 σ of heading, pitch, roll (arcmin), of α, ε̂_3 and Δâ_y0, and where it comes
/// from; null when the result has none.
nlohmann::ordered_json sigma_json(const Site& site, const AlignmentEstimate& f);
/// filter.measured_noise: the readings' noise fitted from the record (per channel ARW in °/√h,
/// VRW in (m/s)/√h, bias instability in °/h or m/s², its correlation time); null when not
/// measured.
nlohmann::ordered_json measured_noise_json(const AlignmentEstimate& f);

}  // namespace sinsalign::io
