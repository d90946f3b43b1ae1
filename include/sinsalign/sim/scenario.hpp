// A scenario: what a file describes, in SI units and radians. It is the alignment's
// configuration (config.hpp: what an onboard system knows) plus, for a simulation, the truth
// (truth.hpp: what only a simulation has), the Monte Carlo dispersions and the flight. The
// library holds no file format: apps/io/scenario_toml.* reads the TOML contract
// (docs/scenario.md) into this struct; validate() checks the physics envelope.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/sim/truth.hpp"

namespace sinsalign {

/// Monte Carlo dispersions: zero-mean normal spreads per axis around the nominal.
struct Dispersion {
    Vec3 accel_bias_sigma_mps2 = Vec3::Zero();
    Vec3 gyro_drift_sigma_radps = Vec3::Zero();
    Vec3 accel_scale_sigma = Vec3::Zero();
    Vec3 gyro_scale_sigma = Vec3::Zero();
    Vec3 alpha0_sigma_rad = Vec3::Zero();
    bool phase_uniform = false;
};

/// Powered flight off the launcher (section 6).
struct Flight {
    bool present = false;
    double thrust_mps2 = 30.0;      ///< specific force along the longitudinal axis y1
    double pitch_rate_radps = 0.0;  ///< turn rate about the body z axis
    double duration_s = 60.0;
};

/// The configuration (a) and the truth (b) side by side. The estimator is built from
/// config() alone; the simulator from config() and truth(). has_truth is false for a
/// configuration that only aligns recorded logs.
struct Scenario : AlignmentConfig, SimulationTruth {
    Dispersion dispersion;
    Flight flight;
    ImuAxes imu;
    bool has_truth = true;
    /// A configuration without truth that leaves timing.duration_s (or average_from_s) out: the
    /// record is the log's window (align --data), whose length sets duration_s (a whole number
    /// of steps T) and average_from_s = 0.75 duration_s (the seed's 450 of 600 s).
    bool duration_from_log = false;
    bool average_from_log = false;

    const AlignmentConfig& config() const noexcept { return *this; }
    AlignmentConfig& config() noexcept { return *this; }
    const SimulationTruth& truth() const noexcept { return *this; }
    SimulationTruth& truth() noexcept { return *this; }
};

/// Which of the Kalman design's noise densities a scenario wrote ([kalman] in a file).
struct KalmanNoiseWritten {
    bool gyro_arw = false, accel_vrw = false;
    bool gyro_bias_instability = false, gyro_bias_correlation = false;
    bool accel_bias_instability = false, accel_bias_correlation = false;
};

/// The simulation side's one rule for what the estimator assumes about noise it was not told:
/// each density of the Kalman design left unwritten is the data sheet's value, the random errors
/// the sensors are drawn from (RandomErrors, the [gyro]/[accel] random keys: the filter matched
/// to its sensors, as a designer holding the data sheet would set it); with no data sheet given
/// it is 0, and the filter uses the floors of KalmanDesign. docs/scenario.md, [kalman].
void assume_data_sheet_noise(Scenario& s, const KalmanNoiseWritten& written) noexcept;

/// One violation of the envelope: the key as in the scenario file, the offending value as text
/// (in the file's units) and what is allowed.
struct Violation {
    std::string key;
    std::string value;
    std::string allowed;
};

/// Every violation at once (empty when the scenario is usable). Values are reported in the
/// file's units (degrees, arcmin, °/h, arcsec) so the message matches what the user wrote.
std::vector<Violation> validate(const Scenario& s);

}  // namespace sinsalign
