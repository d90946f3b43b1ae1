// What only a simulation has (issue 10, part (b) of the scenario): the true attitude, the sensor
// errors of (2), (3), (5), the random errors and the launcher's sway. The simulator is built
// from AlignmentConfig + SimulationTruth; the estimator never sees this header.
#pragma once

#include "sinsalign/core/quaternion.hpp"
#include "sinsalign/sim/sway_params.hpp"

namespace sinsalign {

/// Sensor error parameters of one triad (eqs 2, 3, 5).
struct TriadErrors {
    Vec3 bias = Vec3::Zero();         ///< Δa_1 (m/s²) or ε_1 (rad/s)
    Vec3 scale_error = Vec3::Zero();  ///< δK_m: the pulse is (1 + δK_m) times its nominal weight
    Vec3 disturbance = Vec3::Zero();  ///< A (m/s²) or B (rad/s), amplitudes of (3)
};

/// Random sensor errors (docs/montecarlo.md); all zero = off.
struct RandomErrors {
    double gyro_arw_radprs = 0.0;              ///< angle random walk, rad/√s
    double accel_vrw_mpsprs = 0.0;             ///< velocity random walk, (m/s)/√s
    double gyro_bias_instability_radps = 0.0;  ///< Gauss-Markov σ, rad/s
    double gyro_bias_correlation_s = 0.0;      ///< Gauss-Markov τ
    double accel_bias_instability_mps2 = 0.0;  ///< Gauss-Markov σ, m/s²
    double accel_bias_correlation_s = 0.0;     ///< Gauss-Markov τ
    bool any() const {
        return gyro_arw_radprs > 0 || accel_vrw_mpsprs > 0 || gyro_bias_instability_radps > 0 ||
               accel_bias_instability_mps2 > 0;
    }
};

struct SimulationTruth {
    Vec3 alpha0_rad = Vec3::Zero();  ///< α(0) = (α_x, α_y, α_z), the true (mean) attitude
    TriadErrors accel;
    TriadErrors gyro;
    double disturbance_frequency_hz = 0.0;      ///< f of (3)
    Vec3 disturbance_phase_rad = Vec3::Zero();  ///< Φ of (3)
    RandomErrors random;
    SwayParams sway;  ///< the launcher's physical sway (docs/sway.md)
};

}  // namespace sinsalign
