// The Monte Carlo module's dispersions: the values one run draws around the nominal scenario
// (docs/montecarlo.md). Simulation side.
#pragma once

#include <cstdint>
#include <stdexcept>

#include "sinsalign/sim/random.hpp"
#include "sinsalign/sim/scenario.hpp"

namespace sinsalign {

/// The values one Monte Carlo run draws (SI, radians): the nominal plus the dispersion.
struct DispersedValues {
    Vec3 accel_bias_mps2 = Vec3::Zero();    ///< Δa_1
    Vec3 gyro_drift_radps = Vec3::Zero();   ///< ε_1
    Vec3 accel_scale_error = Vec3::Zero();  ///< δK_m^W
    Vec3 gyro_scale_error = Vec3::Zero();   ///< δK_m^φ
    Vec3 alpha0_rad = Vec3::Zero();         ///< α(0), α_y wrapped to (−π, π]
    Vec3 phase_rad = Vec3::Zero();  ///< Φ: uniform in [−π, π) when phase_uniform, else nominal
};

/// Draws one run's values from `rng` around the nominal scenario with its [dispersion] spreads:
/// always 15 normals (accel bias x, y, z, gyro drift, accel scale, gyro scale, α(0), in that
/// order) and 3 uniforms (the phases), whether or not a spread is zero or phase_uniform is set, so
/// the draws that follow (the random sensor errors) never depend on which spreads are on. A zero
/// spread gives exactly the nominal value.
DispersedValues sample_dispersion(const Scenario& nominal, Rng& rng) noexcept;

/// A run whose dispersed values leave the envelope of validate() (apply_dispersion).
class DispersionError : public std::invalid_argument {
  public:
    using std::invalid_argument::invalid_argument;
};

/// The nominal scenario with the values drawn for run `run_index` of the campaign seeded with
/// `campaign_seed` in place of the nominal ones, validated like a file (validate()): a value
/// outside the envelope (a draw far in the tail, or a nominal near its limit) throws
/// DispersionError "Monte Carlo run K of seed S drew accel.bias_mps2[0] = 0.63: must be in
/// (-0.5, 0.5) (m/s^2); ...", so that no run outside the model's domain is ever averaged in.
Scenario apply_dispersion(const Scenario& nominal, const DispersedValues& v,
                          std::uint64_t campaign_seed, long run_index);

/// The nominal values as a DispersedValues (what a run with all spreads zero draws).
DispersedValues nominal_values(const Scenario& s);

}  // namespace sinsalign
