// Kalman fine alignment (issue 11, docs/methods.md): a linear Kalman filter on the six
// body-frame channels in the cumulative (velocity/angle) domain, with a disturbance model that
// has no power at DC, and the seed's angles as a fixed function of its constant states.
//
// Per channel i (gyro x, y, z, accelerometer x, y, z; body frame 1) the measurement is the
// telescoped sum of the raw stream (8) since start(),
//     Y_i[k] = T Σ_{j ≤ k} r_i^ПФ[j] = y_i(t_k) − y_i(t_0)        (y: the T1-filtered cumulative
//     (6))
// and the model is
//     Y = p + d + v,
//     p' = c + n          (n white, PSD N² = ARW² or VRW²: the cumulative reading is a random walk)
//     c' = w_c            (the mean reading Ω_1^c or a_1^c: a constant, or a random walk of PSD
//                          2σ_b²/τ_b for a Gauss-Markov bias instability)
//     d = x2,  x1' = x2,  x2' = −ω0² x1 − 2ζω0 x2 + w   (the disturbance (3) in the cumulative
//                          domain: s/(s² + 2ζω0 s + ω0²) of white noise — no power at DC, because
//                          the integral of a sway is bounded; variance σ_d² = (A/ω_lo)²/2)
//     v                   (white: the quantization of the cumulative reading, one pulse / √12)
// State per channel: x = (p, c, x1, x2). The three channels of a triad share F, Q, H, R and so one
// 4×4 covariance: two covariances, six state vectors. The estimate is the analytic solution
// (14)-(27) of ĉ (so it converges to the analytic limit by construction), and its covariance is
// J diag(P_cc) Jᵀ with J the Jacobian of (14)-(27) at ĉ.
//
// What this state leaves out and why (docs/methods.md, "Observability"): the physical unknowns
// α (3), ε_1 (3), Δa_1 (3) enter the six readings only through six combinations. The horizontal
// accelerometer errors are indistinguishable from tilt (δα = Δa_h/g) and the east drift from
// azimuth (δα_y = ε_E/(Ω cos(φ+μ))); the filter estimates the six observable combinations, which
// are exactly the mean readings.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string_view>

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/methods/copyable.hpp"

namespace sinsalign {

/// One triad's filter model (public for the tests and the docs' numbers).
struct KalmanTriadModel {
    Eigen::Matrix4d phi = Eigen::Matrix4d::Identity();  ///< transition over T
    Eigen::Matrix4d q = Eigen::Matrix4d::Zero();        ///< process noise over T
    double r = 0.0;                                     ///< measurement noise variance of Y
    Eigen::Matrix4d p0 = Eigen::Matrix4d::Zero();       ///< prior covariance (before Y_0 = 0)
};

/// Builds the discrete model of one triad: exact discretization (Van Loan) of the continuous one
/// above over dt_s. noise_density: N (rad/√s or m/s/√s, the floor already applied); bias_rw_psd:
/// PSD of c' (2σ_b²/τ_b or 0); amplitude: A or B; quantum: the pulse weight; prior: of c.
KalmanTriadModel make_kalman_triad_model(double dt_s, double noise_density, double bias_rw_psd,
                                         double amplitude, double min_frequency_hz, double damping,
                                         double quantum, double prior);

/// The Kalman alignment as an AlignmentMethod. Per step (step(), estimate()): no allocation, no
/// exception, fixed work, deterministic.
class KalmanAlignment final : public CopyableMethod<KalmanAlignment> {
  public:
    /// pulses: the quantization of the cumulative readings (the nominal pulse weights, kept once
    /// in AlignmentConfig::pulses); step_period_s: the step T of the 20 Hz stream.
    KalmanAlignment(const Site& site, const KalmanDesign& d, const PulseWeights& pulses,
                    double step_period_s);

    std::string_view name() const noexcept override { return "kalman"; }
    TimeLine time_line() const noexcept override { return TimeLine::last_estimate; }

    void start(const AnalyticSolution& coarse) noexcept override;
    void step(const RateSample& s) noexcept override;
    MethodEstimate estimate() const noexcept override;

    /// The estimated mean readings ĉ: Ω_1^c (rad/s) then a_1^c (m/s²).
    Array6 mean_readings() const noexcept;

  private:
    using Vec4 = Eigen::Vector4d;
    void update(int triad, const double* z) noexcept;

    Site site_;
    KalmanTriadModel model_[2];
    Eigen::Matrix4d p_[2];       ///< covariance per triad
    Vec4 x_[6];                  ///< state per channel (p, c, x1, x2)
    Array6 y_ = Array6::Zero();  ///< Y, the telescoped sum of (8) since start()
    bool started_ = false;
};

}  // namespace sinsalign
