// What an alignment is configured with (issue 10, part (a) of the scenario): what an onboard
// system knows before it reads a single pulse. The site, the timing, the nominal pulse weights
// and the design of the filters and of the method. Nothing here is simulated truth: the true
// attitude, the sensor errors, the disturbances and the noise live in truth.hpp, which the
// estimator never includes.
#pragma once

#include <array>
#include <optional>

#include "sinsalign/core/earth.hpp"

namespace sinsalign {

/// Chebyshev type I design parameters of one filter (docs/filters.md).
struct ChebyshevParams {
    int order = 4;           ///< number of poles
    double ripple_db = 0.5;  ///< pass-band ripple
    double edge_hz = 1.0;    ///< pass-band edge (where the response leaves the ripple band)
};

/// The three Chebyshev filters of the seed and their defaults (docs/filters.md justifies them).
struct FilterDesign {
    ChebyshevParams t1{4, 0.5, 1.0};    ///< (6)-(7): at T1 on angle and velocity increments
    ChebyshevParams t{2, 0.5, 0.02};    ///< (9)-(10): at T on rates and accelerations
    ChebyshevParams chi{4, 0.5, 0.05};  ///< (40)-(41): at T on the estimates χ
};

/// Closed-loop design of the observers (docs/observers.md): every gain follows from these.
/// The time line keys are optional: unset, resolve_time_line() derives them from the timing.
struct ObserverDesign {
    double leveling_bandwidth_radps = 0.06;  ///< ω of the third-order leveling loop (30)-(32)
    double vertical_bandwidth_radps = 0.06;  ///< ω_n of the vertical-error loop (34)
    double vertical_damping = 0.7071067811865476;
    double azimuth_bandwidth_radps = 0.05;  ///< ω_n of the azimuth loop (35)-(36)
    double azimuth_damping = 0.7071067811865476;
    double drift_bandwidth_radps = 0.05;  ///< ω_n of the drift loop (38)
    double drift_damping = 0.7071067811865476;
    std::optional<double> filter_start_s;  ///< the filter (9) starts here (default 2 s)
    std::optional<double> coarse_from_s;   ///< start of the coarse mean of the rates (8) (2 s)
    std::optional<double> start_s;  ///< the method starts here from the coarse solution (60 s)
};

/// Design parameters of the Kalman alignment, SI. The noise densities come from the scenario's
/// random-error keys ([gyro] arw, [accel] vrw, bias instabilities); where they are zero the floors
/// apply. The disturbance model needs only a lower bound of the sway frequency and an upper bound
/// of the amplitudes, not the frequency itself.
struct KalmanDesign {
    // sensor noise (the scenario's random-error keys)
    double gyro_arw_radprs = 0.0;              ///< angle random walk N_g, rad/√s
    double accel_vrw_mpsprs = 0.0;             ///< velocity random walk N_a, (m/s)/√s
    double gyro_bias_instability_radps = 0.0;  ///< Gauss-Markov σ of the drift, rad/s
    double gyro_bias_correlation_s = 0.0;      ///< its τ, s
    double accel_bias_instability_mps2 = 0.0;  ///< Gauss-Markov σ of the bias, m/s²
    double accel_bias_correlation_s = 0.0;     ///< its τ, s
    // floors of the random-walk densities (used where the keys are smaller): they set how long
    // the filter smooths the ends of the record when the sensors are quiet (docs/methods.md)
    double gyro_arw_floor_radprs = 1e-8;   ///< ≈ 3.4e-5 °/√h
    double accel_vrw_floor_mpsprs = 1e-5;  ///< ≈ 6e-4 m/s/√h
    // the disturbance (3): amplitudes (upper bounds) and the lowest frequency
    double disturbance_gyro_radps = 2.1875e-5;   ///< B: the seed's 4.512 °/h
    double disturbance_accel_mps2 = 2.934;       ///< A: the seed's
    double disturbance_min_frequency_hz = 0.25;  ///< ω0 = 2π f_lo of the disturbance model
    double disturbance_damping = 0.5;            ///< ζ of the disturbance model
    // prior spread of the mean readings around the coarse solution's
    double prior_gyro_radps = 1e-5;  ///< ≈ 2 °/h
    double prior_accel_mps2 = 0.2;
};

/// Design of the i0kf alignment (docs/methods.md, "i0kf"), SI. Its noise densities are the
/// KalmanDesign's (the scenario's random-error keys, with the same floors). The disturbance
/// models need only bounds: of the accelerometer harmonic (3), of the sway's residual velocity and
/// angle; the wind needs none (the method tests a bank of hypotheses on the data).
struct I0KfDesign {
    double disturbance_accel_mps2 = 2.934;       ///< A of (3), an upper bound (the seed's)
    double disturbance_min_frequency_hz = 0.25;  ///< lowest frequency of (3)
    double disturbance_damping = 0.5;            ///< ζ of its DC-free model
    double sway_velocity_mps = 0.1;   ///< velocity left by the sway once r is estimated, bound
    double sway_frequency_hz = 2.0;   ///< centre of its DC-free model
    double sway_angle_rad = 1e-3;     ///< vertical sway angle, bound (≈ 206″)
    double lever_arm_prior_m = 10.0;  ///< σ of the lever arm's prior when not configured
    double lever_arm_known_m = 1e-3;  ///< σ of the prior about a configured [imu] lever_arm_m
    double reference_s = 60.0;  ///< t_r: the Earth frame of the vertical channel is fixed here
};

struct Timing {
    double sample_period_s = 0.001;  ///< T1, the sensors' sampling period
    double step_period_s = 0.05;     ///< T, the alignment step's period
    double duration_s = 600.0;       ///< whole alignment
    double average_from_s = 450.0;   ///< start of the averaging window (42)
    /// T / T1 as an integer (validate() checks it is whole).
    int ratio() const;
    long ticks_t1() const;  ///< number of T1 ticks in the run
    long ticks_t() const;   ///< number of T steps in the run
};

/// Nominal pulse weights: what one count of a sensor is worth (the data sheet's value, not the
/// true weight, which has the scale error).
struct PulseWeights {
    double gyro_rad = 0.0;   ///< Δφ_H1
    double accel_mps = 0.0;  ///< ΔW_H1
};

/// How a foreign IMU's rows map onto the body frame 1 ([imu], docs/scenario.md): body axis i is
/// sign[i] times the IMU's axis axis[i] (0 = x, 1 = y, 2 = z), the same for both triads. A
/// rotation: a signed permutation with determinant +1 (validate() refuses a left-handed one).
/// Onboard knowledge (how the IMU is mounted); only the imu-text log format (docs/raw_log.md)
/// uses it. A Scenario carries one (Scenario::imu).
struct ImuAxes {
    std::array<int, 3> axis{0, 1, 2};
    std::array<int, 3> sign{1, 1, 1};
    /// Rows of the imu-text format: per-tick increments (rad, m/s) or rates (rad/s, m/s²), the
    /// rates multiplied by T1.
    bool rates = false;
    bool present = false;  ///< the [imu] table was given
    /// +1 for a rotation, -1 for a reflection, 0 when an axis is repeated.
    int determinant() const;
};

struct AlignmentConfig {
    EarthConstants earth;
    double latitude_rad = 0.0;  ///< φ, geocentric
    double azimuth_rad = 0.0;   ///< N
    /// The site given as geodetic latitude and height ([site] geodetic_latitude_deg, height_m):
    /// latitude_rad is then its geocentric φ (φ + μ = the geodetic latitude, (1)) and gravity the
    /// WGS-84 normal gravity there (gravity_mps2) instead of (1)'s g_e (1 + β sin² φ).
    bool geodetic_site = false;
    double geodetic_latitude_rad = 0.0;
    double height_m = 0.0;
    double gravity_mps2 = 0.0;  ///< > 0: the site's g (WGS-84 normal gravity); 0: (1)
    PulseWeights pulses;
    Timing timing;
    FilterDesign filters;
    ObserverDesign observer;
    KalmanDesign kalman;
    I0KfDesign i0kf;
    /// [imu] lever_arm_m: the sensors' position from the launcher's pivot, body axes, m, when the
    /// installation gives it (i0kf then holds its estimate near it; otherwise it estimates it).
    bool lever_arm_known = false;
    Vec3 lever_arm_m = Vec3::Zero();
    /// The compensated chain (docs/sway.md): the readings are turned into a frame frozen at the
    /// start before they reach the filters, so the sway's rotation never reaches the averaging.
    bool compensate_sway = false;

    Site site() const { return make_site(earth, latitude_rad, azimuth_rad, gravity_mps2); }
};

/// The observers' time line, resolved (s). Rule for unset keys: the defaults 2, 2 and 60 s suit
/// the seed's ten-minute run; for a run whose averaging window starts before 150 s the start is
/// 40 % of average_from_s and the filter and coarse-mean starts 1/30 of that, so a valid short
/// scenario is not refused for a default it never wrote. Set keys are kept as set.
struct ResolvedTimeLine {
    double filter_start_s = 2.0;
    double coarse_from_s = 2.0;
    double start_s = 60.0;
};
ResolvedTimeLine resolve_time_line(const ObserverDesign& o, const Timing& t);

/// The T step at or after time t_s (the first step n with n T >= t_s).
long step_at(double t_s, double step_period_s);

}  // namespace sinsalign
