// The linear model of the seed's estimation chain for random sensor errors (docs/montecarlo.md,
// "Random errors"): the paths by which a reading error reaches each estimate, their transfer
// functions and noise-equivalent averaging times. Estimator side: the design alone (filters,
// observer gains, timing); the Monte Carlo prediction (sim/montecarlo.hpp) and the observers'
// σ from a record's measured noise (pipeline.hpp) both use it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <complex>

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/filters.hpp"
#include "sinsalign/estimator/observers.hpp"

namespace sinsalign {

/// The paths by which a random sensor error reaches an estimate (docs/montecarlo.md). Each is the
/// chain T1 filter (6) × differencing (8) × T filter (9) × loop(s) × χ filter (40) × running mean
/// (42), the loops being:
///  level: the third-order leveling loop (30)-(32), tilt from the horizontal accelerometer error;
///  vertical: the vertical-error loop (34); azimuth: the azimuth loop (35)-(36) on the east rate
///  error; drift: the drift loop (38) on the north and vertical rate errors;
///  level_azimuth, level_drift: a tilt error from the leveling loop leaking Ω into the azimuth or
///  drift loop.
enum class NoisePath : int { level, vertical, azimuth, drift, level_azimuth, level_drift };
inline constexpr int kNoisePathCount = 6;
const char* noise_path_name(NoisePath p) noexcept;

/// The linear model of the estimation chain of an alignment design (the configuration alone), for
/// random inputs: every path's transfer function H(f) from a rate (or acceleration) error to the
/// final estimate, with unit DC gain (the DC gains are the Jacobian of McPrediction). The loops are
/// the continuous closed loops of docs/observers.md (their Euler steps at T differ by O(ωT) = 0.3
/// %), the filters and the mean their exact discrete responses.
class NoiseChainModel {
  public:
    explicit NoiseChainModel(const AlignmentConfig& config);

    /// |H(f)|² of a path (1 at f = 0).
    double gain_sq(NoisePath p, double f_hz) const;
    /// The loop part of a path alone (complex, 1 at f = 0): for the azimuth loop, the estimate's
    /// error over the east rate error / Ω cos(φ+μ), (K_α̇ s + K_α) / (s² + K_α̇ s + K_α).
    std::complex<double> loop_response(NoisePath p, double f_hz) const;
    /// The noise-equivalent averaging time T_eff = 1 / ∫_{−∞}^{∞} |H(f)|² df: white noise of PSD
    /// N² at the input leaves a standard deviation N/√T_eff at the output (T_eff = T_w, the
    /// window, for the running mean alone). Simpson's rule on [0, f_max].
    double noise_equivalent_time_s(NoisePath p) const;
    /// The fraction of a stationary Gauss-Markov input's variance σ² (correlation time τ) that
    /// reaches the output: ∫ S(f)|H(f)|² df / σ² with S = 2σ²τ / (1 + (2πfτ)²); → 1 for τ → ∞
    /// (a constant bias), → 2τ/T_eff for τ → 0 (white noise of PSD 2σ²τ).
    double gauss_markov_fraction(NoisePath p, double tau_s) const;
    /// The averaging window T_w = n·T of (42).
    double window_s() const noexcept { return n_mean_ * step_period_s_; }
    /// Closed-form T_eff of the loop and the mean alone (no prefilters, no χ filter):
    /// T_w² / (T_w + 2 ∫_0^∞ (1 − h_step(t))² dt), with ∫(1 − h_step)² = 1/(2·2ζω) for the
    /// second-order loops and 1/(3ω) for the third-order leveling loop (docs/montecarlo.md).
    /// Defined for level, vertical, azimuth and drift; 0 for the two-loop paths.
    double loop_only_time_s(NoisePath p) const noexcept;

  private:
    SeedFilters filters_;
    ObserverGains gains_;
    double g_ = 9.8;
    int ratio_ = 50;
    double sample_period_s_ = 0.001, step_period_s_ = 0.05;
    int n_mean_ = 3000;
    double f_max_hz_ = 1.0;
    long intervals_ = 2;
    /// Σ Simpson weights × integrand over the grid of [0, f_max].
    template <class F>
    double integrate(F&& integrand) const;
};

/// Which path carries reading channel j (gyro x, y, z, accel x, y, z) to estimate i (the order of
/// MethodEstimate::covariance and McErrors: α_x, α_y, α_z, ε_x3, ε_y3, Δa_y0); false when none does
/// (the Jacobian entry is zero then).
bool noise_path_of(int error_index, int channel, NoisePath* path) noexcept;

/// One reading channel's random terms, SI (gyro: rad/√s, rad/s; accelerometer: (m/s)/√s, m/s²):
/// white rate noise N (ARW, VRW) and a first-order Gauss-Markov bias (σ, τc), as the scenario's
/// random-error keys or as fitted from a record's Allan deviation (allan.hpp).
struct ChannelNoise {
    double white = 0.0;
    double gm_sigma = 0.0;
    double gm_correlation_s = 0.0;
};
/// Gyro x, y, z, then accelerometer x, y, z (body axes).
using ReadingNoise = std::array<ChannelNoise, 6>;

/// The random part of the seed's observers' result (44)-(45), through the chain model:
///   Var(e_i) = Σ_j J_ij² (N_j² / T_eff,path(i,j) + σ_j² · fraction_path(i,j)(τ_j)),
/// J = ∂ estimate / ∂ mean reading (information_bound.hpp's analytic_jacobian). Diagonal (the
/// paths are treated as independent, as the Monte Carlo prediction does; docs/montecarlo.md).
Eigen::Matrix<double, 6, 6> observer_noise_covariance(const NoiseChainModel& model,
                                                      const Eigen::Matrix<double, 6, 6>& jacobian,
                                                      const ReadingNoise& noise);

}  // namespace sinsalign
