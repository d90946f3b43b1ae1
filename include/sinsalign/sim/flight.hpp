// The flight off the launcher (seed, section 6), simulation side: a truth trajectory of a powered
// ascent, the flight's sensors, the first-order error budget, and simulate_flight, which flies the
// onboard navigator (estimator/strapdown.hpp: gravity, compensation with M_α and ε̂_1, strapdown
// integration) against the truth after an alignment run. docs/navigation.md.
//
// Per-tick code (FlightTruth::step, ErrorBudget::step) allocates nothing, throws nothing and is
// deterministic.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <vector>

#include "sinsalign/core/quaternion.hpp"
#include "sinsalign/estimator/strapdown.hpp"
#include "sinsalign/sim/scenario.hpp"
#include "sinsalign/sim/sensor_sim.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign {

/// Truth of the powered ascent: in frame i the body turns at `pitch_rate` about its own z axis
/// (the Earth rate no longer acts), L(t) = S_α ∘ Z(ω t); the specific force is `thrust` along y1;
/// velocity and position are integrated by RK4 (`substeps` per T1 tick) with the shared gravity.
class FlightTruth {
  public:
    FlightTruth(const GravityModel& gravity, const Flight& flight, const Quat& q_i_1_start,
                const Vec3& v_i_start, double t1_s, int substeps = 1) noexcept;

    void step() noexcept;  ///< advances one T1 tick
    const NavState& state() const noexcept { return x_; }

    Vec3 body_rate_1() const noexcept { return Vec3(0.0, 0.0, w_); }       ///< ω_1, rad/s
    Vec3 specific_force_1() const noexcept { return Vec3(0.0, f_, 0.0); }  ///< f_1, m/s²
    Quat attitude_at(double t_s) const noexcept;       ///< L(t) = S_α ∘ Z(ω t)
    Vec3 specific_force_i(double t_s) const noexcept;  ///< L(t) ∘ f_1 ∘ L̃(t)
    /// ΔV(t) = ∫_0^t specific force dt in frame i, closed form.
    Vec3 delta_v_i(double t_s) const noexcept;
    /// Exact cumulative body-frame angle (rad) and velocity (m/s) at t: (0, 0, ω t), (0, F t, 0).
    Array6 true_cumulative_at(double t_s) const noexcept;

  private:
    GravityModel g_;
    Quat q0_;
    Mat3 c0_;  ///< matrix of S_α (body-at-start components -> frame i)
    double w_, f_, t1_s_, h_;
    int substeps_;
    long n_ = 0;
    NavState x_;
};

/// The sensors in flight: the alignment's pulse model (SensorSimulator: floor of the true
/// cumulative over (1 + δK)·quantum) fed with the flight's constant body rate and specific force
/// plus the scenario's gyro drifts and accelerometer biases; no launcher disturbances (3).
SensorSimulator make_flight_sensors(const Scenario& s, const FlightTruth& truth);

/// One source of the first-order error budget, propagated along the truth trajectory:
///   ψ̇ = −L(t) δω_1,   δV̇ = −ψ × f_i(t) + L(t) δf_1 + G δp,   δṗ = δV,
/// with ψ the attitude error (q_true = exp(ψ) ∘ q_nav, small, frame i). ψ(0) = φ gives
/// δV = ΔV × φ to first order when nothing else acts.
struct ErrorSource {
    Vec3 psi0_rad = Vec3::Zero();  ///< initial attitude error φ, frame i
    Vec3 dw_1 = Vec3::Zero();      ///< constant rate error of the compensated gyros, body, rad/s
    Vec3 df_1 = Vec3::Zero();      ///< constant error of the accelerometer readings, body, m/s²
};

/// Navigation minus truth of one source (first order).
struct ErrorTerm {
    Vec3 attitude_rad = Vec3::Zero();  ///< ψ, frame i
    Vec3 velocity_mps = Vec3::Zero();  ///< δV, frame i
    Vec3 position_m = Vec3::Zero();    ///< δp, frame i
};

/// The budget's sources, in this order.
enum BudgetTerm : int {
    kAttitudeTerm = 0,  ///< the initial attitude error left by the alignment
    kAccelBiasTerm,     ///< Δa_1/(1 + δK^W): no accelerometer compensation in flight
    kAccelScaleTerm,    ///< −δK^W/(1 + δK^W)·f_1
    kGyroDriftTerm,     ///< ε_1/(1 + δK^φ) − ε̂_1: what the drift estimate leaves
    kGyroScaleTerm,     ///< −δK^φ/(1 + δK^φ)·ω_1
    kBudgetTerms
};

/// Propagates the linear error model of every budget term by RK4 at T1 along a FlightTruth.
class ErrorBudget {
  public:
    ErrorBudget(const GravityModel& gravity, const FlightTruth& truth,
                const std::array<ErrorSource, kBudgetTerms>& sources, double t1_s) noexcept;
    /// Advances one tick; p_truth is the truth position at the start of the tick.
    void step(const Vec3& p_truth_i) noexcept;
    const ErrorTerm& term(int k) const noexcept { return terms_[static_cast<size_t>(k)]; }
    ErrorTerm total() const noexcept;

  private:
    using State = Eigen::Matrix<double, 9, 1>;
    State deriv(const State& x, const ErrorSource& src, double t, const Mat3& grad) const noexcept;
    GravityModel g_;
    FlightTruth truth_;  ///< a copy: its attitude and force are functions of time alone
    std::array<ErrorSource, kBudgetTerms> src_;
    std::array<ErrorTerm, kBudgetTerms> terms_;
    double t1_s_;
    long n_ = 0;
};

/// The attitude error of an estimate: the small turn that takes it to the truth, as a rotation
/// vector in the base frame: rotation_vector(q_true ∘ q̃_est) ("true minus estimate", like the
/// seed's δα = α − α̂).
inline Vec3 attitude_error(const Quat& q_true, const Quat& q_est) {
    return rotation_vector(q_true * q_est.conjugate());
}

/// One row of the flight history (navigator minus truth).
struct FlightSample {
    double t_s = 0.0;
    NavState truth;
    ErrorTerm ideal;      ///< error-free increments, exact start
    ErrorTerm aligned;    ///< the scenario's sensors, compensated, starting at M_α
    ErrorTerm predicted;  ///< the budget, all terms (FlightResult::predicted)
};

/// The whole flight.
struct FlightResult {
    Flight flight;
    long ticks = 0;
    Vec3 delta_v_i = Vec3::Zero();  ///< ΔV: the truth's integrated specific force, frame i, m/s
    NavState truth_start, truth_end, ideal_end, aligned_end;
    ErrorTerm ideal;                                 ///< at the end
    ErrorTerm aligned;                               ///< at the end
    Vec3 initial_attitude_error_rad = Vec3::Zero();  ///< φ = attitude_error(truth.q_0_1, M_α)
    std::array<ErrorSource, kBudgetTerms> sources{};
    std::array<ErrorTerm, kBudgetTerms> budget{};  ///< at the end, per term (first order)
    /// What the first order leaves of a constant attitude error: the exact (R(−φ) − I)·ΔV minus
    /// ΔV × φ, i.e. (R(−φ) − I + [φ×])·ΔV, and its integral for the position (≈ −|φ|²/2 of the
    /// part of ΔV across φ; 0.1 m/s for the seed's 40′ azimuth error over 1.8 km/s).
    ErrorTerm attitude_second_order;
    /// The sensor terms are propagated through the true attitude, the navigator projects its
    /// readings through its own: −φ × (Σ of the sensor terms), second order too (4e-3 m/s here).
    ErrorTerm attitude_sensor_cross;
    /// Σ of the budget terms + attitude_second_order + attitude_sensor_cross.
    ErrorTerm predicted;
    double velocity_quantum_mps = 0.0;  ///< unmodelled quantization: below one pulse per axis
};

/// Flies the scenario's [flight] from the end of the alignment `run`: frame i fixed at the end of
/// the alignment, truth from the true α(0) (run.truth.q_0_1), the aligned navigator from M_α and
/// ε̂_1 (run.filter), the ideal navigator from the truth with exact increments. Records a sample
/// every `history_period_s` (and at 0 and the end) into `history` when given. The flight's sensors
/// draw the scenario's random errors from `noise_stream` when given (flight_stream()).
FlightResult simulate_flight(const Scenario& s, const AlignmentRun& run,
                             std::vector<FlightSample>* history = nullptr,
                             double history_period_s = 0.1, const Rng* noise_stream = nullptr);

}  // namespace sinsalign
