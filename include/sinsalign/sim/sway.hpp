// A swaying launcher, simulation side (issue 12): one consistent rigid-body motion of the sensor
// block instead of the independent harmonics of the seed's (3). docs/sway.md derives everything.
//
// Motion. The body is turned from its mean attitude q_0_1m (S_α of the truth α(0)) by the small
// rotation θ(t) about its own axes, exactly (no linearisation):
//   q_0_1(t) = q_0_1m ∘ exp(θ(t)),   C_0_1(t) = C_0_1m R(θ),  R(θ) = e^[θ×],
//   θ_i(t) = a_i sin(2πf t + φ_i) + θ_r,i(t),
// θ_r,i the output of θ̈ + 2ζω_n θ̇ + ω_n² θ = w (white), scaled to the requested stationary RMS,
// started from its stationary distribution and discretized exactly per T1 tick; inside a tick the
// random part follows the cubic Hermite interpolant of its two end states (θ_r, θ̇_r), so the
// path is C¹ and the pulses integrate a well-defined motion. The pivot is fixed to the Earth at the
// launch point; the sensors sit at r (body axes) from it.
//
// Rates (body axes), with ω_rel = J_r(θ) θ̇ the body's rate relative to the mean attitude
// (J_r(θ) = I − B[θ×] + C[θ×]², A = sinφ/φ, B = (1−cosφ)/φ², C = (φ−sinφ)/φ³, φ = |θ|):
//   gyro   ω_1 = R(θ)ᵀ Ω_1n + ω_rel,                                     Ω_1n = C_1m_0 Ω_0,
//   accel  f_1 = R(θ)ᵀ a_1n + ω̇_rel × r + ω_rel × (ω_rel × r) + 2 (R(θ)ᵀ Ω_1n) × (ω_rel × r),
// i.e. f_0 = a_0 + p̈_0 + 2Ω_0 × ṗ_0 for the sensor point p_0 = C_0_1 r, rotated into the body
// (a_0 = (0, g, 0) already holds the Earth's centripetal term; Ω_0 × (Ω_0 × r), ~1e-8 m/s², and
// the gravity gradient over r are left out: both are static to far below a pulse).
// Integration per tick (docs/sway.md, "Integration"): the first-order parts in closed form,
// exactly — ∫θ̇ = Δθ, ∫θ for the harmonic part (two precomputed vectors per channel times sin and
// cos ωt, kept by a rotation recurrence re-synchronised exactly every 64 ticks) and for the random
// part (the exact integral of its cubic), ∫ ω̇_rel × r = [ω_rel × r]; only the nonlinear remainder
// (second order and up: coning, centripetal, gravity and Earth rate in tilted axes, Coriolis) by
// quadrature, on a coarse grid of H = M T1 with 2π·2f_max·H <= 0.26 (M = 1 for fast sway): its
// cumulative by the 4-node Adams–Moulton rule between grid nodes and the cubic Hermite in
// between. The random part's exact transition is drawn every m T1 (m a multiple of M), with
// ⅔ζω_n m T1 <= 2e-3: the cubic between samples keeps the variance of θ̇_r within 0.2 % (the
// part it leaves out lies above 1/(2 m T1), far beyond every filter edge). The error is below
// 1e-7 of a pulse per tick (tests/test_sway.cpp).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "sinsalign/core/earth.hpp"
#include "sinsalign/core/quaternion.hpp"
#include "sinsalign/estimator/readings.hpp"
#include "sinsalign/sim/random.hpp"
#include "sinsalign/sim/sway_params.hpp"

namespace sinsalign {

/// Six channels: gyro x, y, z (rad), accelerometer x, y, z (m/s), body axes (the same alias as in
/// sensor_chain.hpp).

/// Exact discretization of the unit-variance 2nd-order process x = [θ, θ̇] over one step h:
/// x[k+1] = phi x[k] + w, Cov w = q; stationary covariance diag(1, ω_n²)
/// (white-noise PSD 4ζω_n³). Scaling and squaring of the Taylor series of e^{Ah} and of
/// ∫_0^h e^{As} G Gᵀ e^{Aᵀs} ds; no cancellation in the small entries of q.
struct SecondOrderDiscrete {
    Eigen::Matrix2d phi;
    Eigen::Matrix2d q;
};
SecondOrderDiscrete discretize_second_order(double omega_n_radps, double zeta, double step_s);

/// The swaying body's true increments, per T1 tick, as differences from the static body's.
/// Copyable and movable (the random stream is held by value); per tick: no allocation, no
/// exception, the same bits for the same seed.
class SwayMotion {
  public:
    /// Throws std::invalid_argument for t1_s <= 0, a negative or non-finite parameter, or a random
    /// RMS > 0 without random_frequency_hz > 0 and random_damping > 0. Draws the random part's
    /// initial states (two normals per axis with RMS > 0, axes x, y, z) from the stream `seed`.
    SwayMotion(const SwayParams& p, const Site& site, const Quat& q_0_1_mean, double t1_s,
               std::uint64_t seed);

    /// Advances one T1 tick (t_n = n T1) and returns the cumulative difference, at t_n, between
    /// the swaying body's true φ_1, W_1 and the static body's Ω_1n t, a_1n t (gyro rad, accel m/s,
    /// body axes): what SensorSimulator adds to its cumulative true values before quantization.
    /// The random part draws two normals per axis with RMS > 0 per tick.
    const Array6& next() noexcept;
    /// The value next() returned last (zeros before the first tick).
    const Array6& cumulative_difference() const noexcept { return out_; }

    long tick() const noexcept { return n_; }
    double time_s() const noexcept { return static_cast<double>(n_) * t1_s_; }
    /// θ(t_n), θ̇(t_n) (total: harmonic + random), and ω_rel(t_n) = J_r(θ) θ̇ (body axes).
    Vec3 theta() const noexcept;
    Vec3 theta_rate() const noexcept;
    Vec3 relative_rate() const noexcept;
    /// The random part alone at t_n.
    Vec3 random_theta() const noexcept;
    Vec3 random_theta_rate() const noexcept;
    /// Ticks per node of the remainder's grid (M) and per random sample (m).
    int coarse_ticks() const noexcept { return m_coarse_; }
    int sample_ticks() const noexcept { return m_sample_; }
    /// q_0_1(t_n) = q_0_1m ∘ exp(θ(t_n)).
    Quat attitude() const;
    /// p_0(t_n) − C_0_1m r: the sensor point's displacement from its mean place, launch frame, m.
    Vec3 sensor_offset_0() const;
    /// ṗ_0(t_n) = C_0_1(t_n) (ω_rel × r): the sensor point's velocity relative to the Earth,
    /// launch frame, m/s.
    Vec3 sensor_velocity_0() const;
    /// The static body's Ω_1n, a_1n (mean attitude), body axes.
    const Vec3& omega_1_static() const noexcept { return omega_1n_; }
    const Vec3& a_1_static() const noexcept { return a_1n_; }
    const SwayParams& params() const noexcept { return p_; }

  private:
    /// The nonlinear remainder and the telescoped parts at one time (see next()).
    struct NodeValues {
        Array6 n;   ///< the nonlinear remainder of the rates (gyro rad/s, accel m/s²)
        Array6 y;   ///< the values interpolated between nodes (without the remainder's integral)
        Array6 dy;  ///< their time derivatives
    };
    NodeValues eval_node(double sin_wt, double cos_wt, double tau) const noexcept;
    void motion_at(double sin_wt, double cos_wt, double tau, Vec3& th, Vec3& thd,
                   Vec3& thdd) const noexcept;
    void remainder(const Vec3& th, const Vec3& thd, const Vec3* thdd, double* n, double* v,
                   double* v_dot) const noexcept;
    Array6 remainder_at(double sin_wt, double cos_wt, double tau) const noexcept;
    void random_state(double tau, Vec3& th, Vec3& thd, Vec3& thdd) const noexcept;
    void setup_grid() noexcept;
    void setup_harmonic() noexcept;
    void setup_random();
    void start_at_zero() noexcept;
    void draw_sample() noexcept;
    void add_sample_integral() noexcept;
    void random_lin_coeffs() noexcept;
    void start_coarse_interval() noexcept;
    void node_ahead() noexcept;
    void start_cubic() noexcept;
    void start_sample_piece() noexcept;
    void harmonic_state(double s, double c, Vec3& th, Vec3& thd) const noexcept;

    SwayParams p_;
    Quat q_0_1m_;
    Vec3 omega_1n_, a_1n_;
    double t1_s_;
    double omega_;  // 2πf
    double f_t1_;   // f T1, cycles per tick
    bool harmonic_ = false;
    bool random_ = false;
    // harmonic part: θ_h = P sin ωt + Q cos ωt (f = 0: θ_h = Q)
    Vec3 hp_ = Vec3::Zero(), hq_ = Vec3::Zero();
    Array6 lin_s_ = Array6::Zero(), lin_c_ = Array6::Zero();  // first-order cumulative: s, c − 1
    Array6 lin_t_ = Array6::Zero();                           // f = 0: the slope
    double cos_step_ = 1.0, sin_step_ = 0.0;                  // cos, sin of ω T1
    double cos_node_ = 1.0, sin_node_ = 0.0;                  // cos, sin of ω H
    double gl_cos_[3]{}, gl_sin_[3]{};  // cos, sin of ω c_q H at the Gauss nodes
    double s_ = 0.0, c_ = 1.0;          // sin, cos of ω t_n
    int resync_in_ = 0;
    // coarse grid: M ticks per node interval
    int m_coarse_ = 1;
    int j_ = 0;  // ticks done in the current coarse interval
    double h_coarse_s_ = 0.0;
    NodeValues ahead_[4]{};  // nodes k, k + 1, ... (k: this interval's start)
    int ahead_count_ = 0;
    int ahead_first_ = 0;  // ring: node k + i is ahead_[(first + i) & 3]
    NodeValues& ahead(int i) noexcept { return ahead_[(ahead_first_ + i) & 3]; }
    Array6 n_prev_[2]{};       // the remainder at nodes k − 2, k − 1
    int node_in_piece_ = 0;    // k within the current smooth piece
    int piece_intervals_ = 1;  // coarse intervals per piece
    Array6 cum_ = Array6::Zero(),
           cum_c_ = Array6::Zero();  // Neumaier sum of its integral at node k
    Array6 y0_ = Array6::Zero(), dy0_ = Array6::Zero(), y1_ = Array6::Zero(), dy1_ = Array6::Zero();
    static constexpr int kMaxCoarse = 50;
    // the interval's cubic at the current tick and its forward differences (start_cubic)
    Array6 poly_ = Array6::Zero(), diff1_ = Array6::Zero(), diff2_ = Array6::Zero(),
           diff3_ = Array6::Zero();
    // random part: the exact transition every m ticks, the cubic in between
    int m_sample_ = 1;
    long sample_start_ = 0;  // its first tick
    double h_sample_s_ = 0.0;
    double inv_h_sample_ = 0.0;  // 1 / h_sample_s_
    SecondOrderDiscrete disc_{};
    Eigen::Matrix2d chol_ = Eigen::Matrix2d::Zero();  // Cholesky factor of disc_.q (unit RMS)
    Rng rng_;
    Vec3 x0_ = Vec3::Zero(), v0_ = Vec3::Zero(), x1_ = Vec3::Zero(), v1_ = Vec3::Zero();
    Vec3 rc_[4] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};  // its monomials in τ
    Vec3 r_int_ = Vec3::Zero(), r_int_c_ = Vec3::Zero();  // ∫θ_r up to the interval (Neumaier)
    Array6 lin_[5]{};                                 // its first-order cumulative: quartic in τ
    Vec3 xr_0_ = Vec3::Zero(), vr_0_ = Vec3::Zero();  // θ_r(0), θ̇_r(0)
    Array6 v_0_ = Array6::Zero();                     // the telescoped [w × r] at t = 0
    long n_ = 0;
    Array6 out_ = Array6::Zero();
};

/// Mean body rate from coning of the harmonic sway, −½⟨θ × θ̇⟩ (rad/s, body axes):
/// component k (i, j, k cyclic) = −½ a_i a_j ω sin(φ_i − φ_j).
Vec3 coning_mean_rate(const SwayParams& p);

/// The whole second-order mean of ω_1 − Ω_1n for the harmonic sway: the coning plus the Earth
/// rate seen in the tilted axes, ½(M − tr M) Ω_1n, M_ij = ⟨θ_i θ_j⟩ = ½ a_i a_j cos(φ_i − φ_j).
Vec3 sway_mean_rate(const SwayParams& p, const Vec3& omega_1_static);

/// Second-order mean of f_1 − f_1,static for the harmonic sway (m/s², body axes):
///   ⟨θ̇ × (θ̇ × r)⟩ + ½⟨θ × (θ × f)⟩ = (M − tr M)(ω² r + ½ f)
/// plus, when omega_1_static is given, the second-order Coriolis terms
///   −2 Σ_ij N_ij (e_i × Ω) × (e_j × r) − Ω × (K × r),  N_ij = ⟨θ_i θ̇_j⟩, K = ⟨θ × θ̇⟩
/// (~1e-9 m/s²). f = 0 Hz: M_ij = θ_i θ_j for the constant θ_i = a_i sin φ_i.
Vec3 lever_arm_mean_force(const SwayParams& p, const Vec3& f_1_static,
                          const Vec3& omega_1_static = Vec3::Zero());

}  // namespace sinsalign
