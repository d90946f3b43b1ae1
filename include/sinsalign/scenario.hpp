// A scenario: everything one alignment (and flight) run needs, in SI units and radians.
// The library holds no file format: apps/io/scenario_toml.* reads the TOML contract
// (docs/scenario.md) into this struct; validate() checks the physics envelope.
#pragma once

#include <string>
#include <vector>

#include "sinsalign/earth.hpp"
#include "sinsalign/quaternion.hpp"

namespace sinsalign {

/// Chebyshev type I design parameters of one filter (docs/filters.md).
struct ChebyshevParams {
    int order = 4;            ///< number of poles
    double ripple_db = 0.5;   ///< pass-band ripple
    double edge_hz = 1.0;     ///< pass-band edge (where the response leaves the ripple band)
};

/// The three Chebyshev filters of the seed and their defaults (docs/filters.md justifies them).
struct FilterDesign {
    ChebyshevParams t1{4, 0.5, 1.0};     ///< (6)-(7): at T1 on angle and velocity increments
    ChebyshevParams t{2, 0.5, 0.02};     ///< (9)-(10): at T on rates and accelerations
    ChebyshevParams chi{4, 0.5, 0.05};   ///< (40)-(41): at T on the estimates χ
};

/// Closed-loop design of the observers (docs/observers.md): every gain follows from these.
struct ObserverDesign {
    double leveling_bandwidth_radps = 0.06;   ///< ω of the third-order leveling loop (30)-(32)
    double vertical_bandwidth_radps = 0.06;   ///< ω_n of the vertical-error loop (34)
    double vertical_damping = 0.7071067811865476;
    double azimuth_bandwidth_radps = 0.05;    ///< ω_n of the azimuth loop (35)-(36)
    double azimuth_damping = 0.7071067811865476;
    double drift_bandwidth_radps = 0.05;      ///< ω_n of the drift loop (38)
    double drift_damping = 0.7071067811865476;
    double filter_start_s = 2.0;  ///< the filter (9) starts here, from the steady state of its input
    double coarse_from_s = 2.0;   ///< start of the coarse (analytic) mean of the rates (8)
    double start_s = 60.0;        ///< the observers start here from the coarse solution
};

/// Random sensor errors (issue 6); all zero = off.
struct RandomErrors {
    double gyro_arw_radprs = 0.0;                ///< angle random walk, rad/√s
    double accel_vrw_mpsprs = 0.0;               ///< velocity random walk, (m/s)/√s
    double gyro_bias_instability_radps = 0.0;    ///< Gauss-Markov σ, rad/s
    double gyro_bias_correlation_s = 0.0;        ///< Gauss-Markov τ
    double accel_bias_instability_mps2 = 0.0;    ///< Gauss-Markov σ, m/s²
    double accel_bias_correlation_s = 0.0;       ///< Gauss-Markov τ
    bool any() const {
        return gyro_arw_radprs > 0 || accel_vrw_mpsprs > 0 || gyro_bias_instability_radps > 0 ||
               accel_bias_instability_mps2 > 0;
    }
};

/// Monte Carlo dispersions (issue 6): zero-mean normal spreads per axis around the nominal.
struct Dispersion {
    Vec3 accel_bias_sigma_mps2 = Vec3::Zero();
    Vec3 gyro_drift_sigma_radps = Vec3::Zero();
    Vec3 accel_scale_sigma = Vec3::Zero();
    Vec3 gyro_scale_sigma = Vec3::Zero();
    Vec3 alpha0_sigma_rad = Vec3::Zero();
    bool phase_uniform = false;
};

/// Powered flight off the launcher (issue 5).
struct Flight {
    bool present = false;
    double thrust_mps2 = 30.0;          ///< specific force along the longitudinal axis y1
    double pitch_rate_radps = 0.0;      ///< turn rate about the body z axis
    double duration_s = 60.0;
};

/// Sensor error parameters of one triad (eqs 2, 3, 5).
struct TriadErrors {
    Vec3 bias = Vec3::Zero();         ///< Δa_1 (m/s²) or ε_1 (rad/s)
    Vec3 scale_error = Vec3::Zero();  ///< δK_m: the pulse is (1 + δK_m) times its nominal weight
    double quantum = 0.0;             ///< nominal pulse weight ΔW_H1 (m/s) or Δφ_H1 (rad)
    Vec3 disturbance = Vec3::Zero();  ///< A (m/s²) or B (rad/s), amplitudes of (3)
};

struct Timing {
    double t1_s = 0.001;            ///< T1, sensor sampling
    double t_s = 0.05;              ///< T, alignment step
    double duration_s = 600.0;      ///< whole alignment
    double average_from_s = 450.0;  ///< start of the averaging window (42)
    /// T / T1 as an integer (validate() checks it is whole).
    int ratio() const;
    long ticks_t1() const;  ///< number of T1 ticks in the run
    long ticks_t() const;   ///< number of T steps in the run
};

struct Scenario {
    EarthConstants earth;
    double latitude_rad = 0.0;   ///< φ, geocentric
    double azimuth_rad = 0.0;    ///< N
    Vec3 alpha0_rad = Vec3::Zero();  ///< α(0) = (α_x, α_y, α_z)
    TriadErrors accel;
    TriadErrors gyro;
    double disturbance_frequency_hz = 0.0;  ///< f
    Vec3 disturbance_phase_rad = Vec3::Zero();  ///< Φ
    Timing timing;
    FilterDesign filters;
    ObserverDesign observer;
    RandomErrors random;
    Dispersion dispersion;
    Flight flight;

    Site site() const { return make_site(earth, latitude_rad, azimuth_rad); }
};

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
