// Flight with the alignment's result (seed, section 6): compensation of the readings with M_α and
// ε̂_1, the launch inertial frame i fixed at the end of the alignment, strapdown integration of
// attitude, velocity and position at T1, a truth trajectory of a powered ascent, and the
// first-order error budget of the flight. docs/navigation.md.
//
// Frame i: the launch frame 0 frozen at the end of the alignment (x_i at the launch azimuth, y_i
// up along the plumb line, z_i completes). It is inertial: the Earth turns in it about the axis
// Ω_0/|Ω_0|, its centre is at −R_0 from the launch point, R_0 = (0, radius, 0) in frame 7.
// Positions are displacements p_i from the launch point at the fix; velocities are inertial
// (at the fix the launcher moves with V_0^H = Ω × R_0).
//
// Per-tick code (Strapdown::step, FlightTruth::step, ErrorBudget::step, the compensator)
// allocates nothing, throws nothing and is deterministic.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <vector>

#include "sinsalign/quaternion.hpp"
#include "sinsalign/scenario.hpp"
#include "sinsalign/sensor_sim.hpp"
#include "sinsalign/simulation.hpp"

namespace sinsalign {

using Mat3 = Eigen::Matrix3d;

/// Gravitation of the Earth in frame i, shared by the truth and the navigator:
///   g(r) = −μ r/|r|³ + κ·ŵ,    r = R_0 + p_i (from the Earth's centre), ŵ = Ω_0/|Ω_0|,
/// a central term plus a constant along the Earth's axis. μ and κ are fitted so that at the
/// launch point g = site.gravitation_0 (= −a_0 + Ω×(Ω×R_0), eq. 31) exactly. The field is
/// symmetric about the Earth's axis, so a body at rest on the turning Earth feels exactly
/// −a_0 + Ω×(Ω×R) at every point of its circle: the navigator fed error-free increments of a
/// stationary body stays on the launch point (the κ term stands in for the ellipsoid's
/// non-central gravitation, about 0.02 m/s², which tilts the plumb line by μ from the radius).
class GravityModel {
  public:
    /// The zero field (tests of the attitude and of the increments).
    GravityModel() = default;
    /// The field fitted at the site; frame i = frame 0 of the site.
    explicit GravityModel(const Site& site);

    /// Gravitation at displacement p_i from the launch point, frame i, m/s².
    Vec3 at(const Vec3& p_i) const noexcept {
        const Vec3 r = r0_i_ + p_i;
        const double n2 = r.squaredNorm();
        if (n2 == 0.0) return axial_;
        const double inv = 1.0 / std::sqrt(n2);
        return axial_ - (mu_ * inv * inv * inv) * r;
    }
    /// ∂g/∂p at p_i: μ/|r|³ (3 r̂ r̂ᵀ − I), 1/s².
    Mat3 gradient(const Vec3& p_i) const noexcept;

    double mu_m3ps2() const noexcept { return mu_; }               ///< μ, m³/s²
    const Vec3& axial_mps2() const noexcept { return axial_; }     ///< κ·ŵ, frame i, m/s²
    const Vec3& launch_point_i() const noexcept { return r0_i_; }  ///< R_0, frame i, m

  private:
    Vec3 r0_i_ = Vec3::Zero();
    double mu_ = 0.0;
    Vec3 axial_ = Vec3::Zero();
};

/// Navigation (or truth) state in frame i.
struct NavState {
    Quat q_i_1 = Quat::Identity();  ///< L: frame 1 (body) is frame i turned by it
    Vec3 v_i = Vec3::Zero();        ///< inertial velocity, frame i, m/s
    Vec3 p_i = Vec3::Zero();        ///< displacement from the launch point, frame i, m
    double t_s = 0.0;               ///< time since the fix (end of the alignment), s
};

/// Which corrections the integrator applies (both on by default; off only for tests that show
/// what they are worth).
struct StrapdownOptions {
    bool coning = true;    ///< (1/12) Δθ_{k−1} × Δθ_k in the rotation vector
    bool sculling = true;  ///< (1/12)(Δθ_{k−1} × Δv_k + Δv_{k−1} × Δθ_k) in the velocity
};

/// The strapdown integrator at T1 in frame i, from body-frame angle and velocity increments
/// (already compensated). One tick k, [t_{k−1}, t_k], T = T1:
///   φ_k   = Δθ_k + (1/12) Δθ_{k−1} × Δθ_k                       (coning)
///   L_k   = L_{k−1} ∘ exp(φ_k)                                  (dL/dt = ½ L ∘ ω_1)
///   Δv_i  = L_{k−1} ∘ (Δv_k + ½ Δθ_k × Δv_k
///                      + (1/12)(Δθ_{k−1} × Δv_k + Δv_{k−1} × Δθ_k)) ∘ L̃_{k−1}  (rotation,
///                      sculling)
///   V_k   = V_{k−1} + Δv_i + g(p_{k−1} + ½ V_{k−1} T)·T           (gravity at the mid-point)
///   p_k   = p_{k−1} + ½ (V_{k−1} + V_k) T
/// The seed writes the velocity in the body frame (dV_1/dt = Ẇ_1 + g_1 − ω_1 × V_1); in the
/// inertial frame i the same motion has no transport term and the increments enter exactly.
class Strapdown {
  public:
    Strapdown(const GravityModel& gravity, const NavState& initial, double t1_s,
              StrapdownOptions options = {}) noexcept;

    /// Advances one T1 tick with the body-frame increments of that tick (rad, m/s).
    void step(const Vec3& dtheta_1, const Vec3& dv_1) noexcept;

    const NavState& state() const noexcept { return x_; }
    long ticks() const noexcept { return n_; }

  private:
    GravityModel g_;
    NavState x_;
    double t1_s_;
    StrapdownOptions opt_;
    Vec3 dtheta_prev_ = Vec3::Zero();
    Vec3 dv_prev_ = Vec3::Zero();
    long n_ = 0;
};

/// The seed's compensation of the readings in flight (section 6), in its clean form: the
/// navigator's attitude starts at M_α and ε̂_1·T1 is subtracted from every angle increment; the
/// velocity increments are used as read (the seed compensates no accelerometer error in flight).
/// (The seed's ω_1 = M_α ∘ (ω_1^a − ε̂_1) ∘ M̃_α, Ẇ_1 = M_α ∘ Ẇ_1^a ∘ M̃_α with L(0) = 1 is the
/// same integration for L_seed = L ∘ M̃_α; docs/navigation.md.)
class ReadingCompensator {
  public:
    ReadingCompensator(const Array6& nominal_weights, const Vec3& eps1_radps, double t1_s) noexcept;
    /// Increments of one tick from the cumulative counts at its end (counts start at zero).
    void increments(const PulseCounts& counts, Vec3& dtheta_1, Vec3& dv_1) noexcept;

  private:
    Array6 weights_;
    Vec3 drift_step_;  ///< ε̂_1·T1, rad
    PulseCounts prev_{};
};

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
