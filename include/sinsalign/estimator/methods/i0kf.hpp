// Alignment on a moving pad (issue 19, docs/methods.md "i0kf"): the attitude integrated at every
// T1 tick from the increments (coning and sculling corrected, as i0), and a Kalman filter in the
// inertial frame i0 on top of it, so that no motion of the body is mistaken for Earth rate.
//
// Velocity channel (every T, boxcar means over the step). With C = C_ib0←i0 (i0: frame 3 frozen
// at t = 0; ib0: the body frozen at t = 0), Q(t) the computed turn ib0 → body, M(t) = ∫ Q dt,
//     V_ib0(t) = C V_i0(t) + M(t) Δa_1 − K(t) ε_1 + L(t) r + δv + d + v,
// V_i0 gravity's integral in i0 (i0.hpp), K(t) = ∫ [f̄×] M dt (f̄ = Q f̂_1, f̂_1 the running mean of
// the body's specific force), L(t) = Q [ω×] (the sensor's velocity about the pivot, r the lever arm
// in body axes), δv and the tilt ψ random walks (VRW, ARW: δv' = −[f×] ψ), d two DC-free
// second-order disturbances per axis (the harmonic (3) and the sway's residual), v the
// quantization. The measurement is linear in vec C: no azimuth linearisation, so the filter starts
// at t = 0 with no coarse solution. The noise states run one covariance recursion whose gain is
// applied to the data and to every regressor column (a two-stage, separate-bias Kalman filter);
// the constant parameters x = (vec C, Δa_1, ε_1, r) collect their normal equations.
//
// Vertical channel (from t_r on: the first 10-s check from 20 s where the velocity solution has
// settled, 0.34′ of level and 10′ of azimuth, at the latest half the record): the exact
// Earth-relative turn of the body since t_r in the frame E' (the estimate at t_r), its vertical
// component z(τ) = c + u_yᵀ(G − I) φ0 + u_yᵀ G C_r (M(t) − M(t_r)) ε_1 + sway + wind, G =
// exp(−[Ω_3×] τ): it carries the up drift that the velocity sees only through a t³ term. The wind
// is a white angle noise of PSD S0 tried over a bank of values; the one with the largest likelihood
// is kept.
//
// Estimate: the static limit's parametrisation (C a rotation, Δa_1 along the estimated vertical,
// ε_1 in the estimated north-up plane: east drift into azimuth, horizontal bias into tilt, as
// (20), (26)) by Gauss–Newton on the accumulated quadratic forms. The result is the attitude at
// the last increment (the hand-over), ε̂_3 (north, up), Δâ_y0, and its covariance.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string_view>

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/methods/copyable.hpp"

namespace sinsalign {

/// The i0kf's solution: the turn C (i0 → ib0 coordinates) and the static-limit parameters.
struct I0KfSolution {
    Eigen::Matrix3d c = Eigen::Matrix3d::Identity();   ///< C_ib0←i0, a rotation
    double delta_a_up_mps2 = 0.0;                      ///< Δa along the vertical (= Δâ_y0)
    double eps_north_radps = 0.0, eps_up_radps = 0.0;  ///< ε̂_x3, ε̂_y3
    Vec3 lever_arm_m = Vec3::Zero();                   ///< r, body axes
    double cost = 0.0;                                 ///< Σ normalised squared innovations
    int hypothesis = -1;  ///< the wind hypothesis kept (−1: velocity channel alone)
    Eigen::Matrix<double, 9, 9> hessian = Eigen::Matrix<double, 9, 9>::Zero();
    /// ε_1: the drift in body axes at t = 0.
    Vec3 eps_1() const { return eps_north_radps * c.col(0) + eps_up_radps * c.col(1); }
};

class I0KfAlignment final : public CopyableMethod<I0KfAlignment> {
  public:
    static constexpr int kParams = 18;     ///< vec C (9), Δa_1 (3), ε_1 (3), r (3)
    static constexpr int kNoise = 18;      ///< δv (3), ψ (3), two DC-free pairs per axis (12)
    static constexpr int kHypotheses = 7;  ///< wind PSD values of the vertical channel
    /// The filters run every second T step (10 Hz, boxcar means over 100 ms: zeros at every
    /// multiple of 10 Hz, so nothing aliases to DC; the lever arm's velocity is exact in them).
    static constexpr int kStepsPerUpdate = 2;

    I0KfAlignment(const AlignmentConfig& config, const Site& site);

    std::string_view name() const noexcept override { return "i0kf"; }
    TimeLine time_line() const noexcept override { return TimeLine::last_estimate; }
    AttitudeInstant attitude_instant() const noexcept override {
        return AttitudeInstant::last_sample;
    }
    bool wants_increments() const noexcept override { return true; }
    void increment(const Array6& delta) noexcept override;
    bool wants_ib0_track() const noexcept override { return true; }
    void increment_with_ib0(const Array6& delta, const Ib0Track& track) noexcept override;
    /// Needs no coarse solution; the T steps run inside increment().
    void start(const AnalyticSolution&) noexcept override {}
    void step(const RateSample&) noexcept override {}
    MethodEstimate estimate() const noexcept override;

    /// The full solution (velocity and vertical channels, the most likely wind hypothesis).
    I0KfSolution solve() const noexcept;
    /// The velocity channel alone.
    I0KfSolution solve_velocity() const noexcept;
    /// q_0_1 at the last increment from a solution, corrected by the velocity filter's estimate
    /// of the tilt noise ψ at the end (tilt_estimate).
    Quat hand_over_attitude(const I0KfSolution& s) const noexcept;
    /// The same with a given ψ (ib0 axes).
    Quat hand_over_attitude(const I0KfSolution& s, const Vec3& tilt) const noexcept;
    /// ψ̂ at the last step given the solution's constants: ŝ_0 − S x (the two-stage filter).
    Vec3 tilt_estimate(const I0KfSolution& s) const noexcept;
    /// The wind PSD (rad²·s) of the hypothesis solve() kept; −1 before the vertical channel runs.
    double wind_psd() const noexcept;
    double time_s() const noexcept { return static_cast<double>(ticks_) * t1_s_; }

  private:
    using Mat18 = Eigen::Matrix<double, kNoise, kNoise>;
    using Cols = Eigen::Matrix<double, kNoise, kParams + 1>;
    using Mat5 = Eigen::Matrix<double, 5, 5>;
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    using Vec6 = Eigen::Matrix<double, 6, 1>;
    struct Vertical {  ///< one wind hypothesis of the vertical channel
        Mat5 p = Mat5::Zero();
        Eigen::Matrix<double, 5, 7> s = Eigen::Matrix<double, 5, 7>::Zero();
        Mat6 n = Mat6::Zero();
        Vec6 r = Vec6::Zero();
        double c = 0.0, logdet = 0.0, r_white = 0.0;
    };

    void after_tick(const Array6& delta, const Ib0Track& track) noexcept;
    /// The step's end: the open segment's sums into the boxes, t_step, their rest out again.
    void end_step(const Ib0Track& track) noexcept;
    void t_step() noexcept;
    void step_integrals() noexcept;
    void velocity_update(const Eigen::Matrix<double, 3, kParams + 1>& y) noexcept;
    Vec3 gravity_ib0() const noexcept;
    void propagate_velocity_states(const Eigen::Matrix3d& fx) noexcept;
    void propagate_disturbances() noexcept;
    void accumulate_normal_equations(const Eigen::Matrix<double, 3, kParams + 1>& nu,
                                     const Eigen::Matrix3d& sk_inv) noexcept;
    /// N in full from its upper triangle (the only one the steps add to).
    Eigen::Matrix<double, kParams, kParams> normal_matrix() const noexcept;
    void try_start_vertical() noexcept;
    void start_vertical(const I0KfSolution& s) noexcept;
    void vertical_update() noexcept;
    Quat attitude_at(const I0KfSolution& s, const Quat& q, const Eigen::Matrix3d& m, double t_s,
                     const Vec3& tilt = Vec3::Zero()) const noexcept;
    static Eigen::Matrix<double, kParams, 1> parameters(const I0KfSolution& s) noexcept;
    Eigen::Matrix3d tilt_covariance(const I0KfSolution& s) const noexcept;
    Vec3 vertical_offset(const I0KfSolution& s, double frozen_up) const noexcept;
    double solve_with(I0KfSolution& s, const Vertical* v, double frozen_up) const noexcept;
    I0KfSolution start_solution() const noexcept;

    Site site_;
    double t1_s_, step_period_s_;
    int ratio_;
    bool lever_known_;
    Vec3 lever_prior_m_;
    double lever_sigma_m_;
    long candidate_step_ = 0, candidate_every_ = 1, latest_step_ = 1, start_step_ = 0;
    I0KfSolution candidate_{};
    bool have_candidate_ = false;
    // models
    Eigen::Matrix2d phi_d_[2], q_d_[2];  ///< DC-free pairs (x1, x2): (3), sway residual
    Eigen::Matrix2d p0_d_[2];
    double noise_g_, noise_a_, quantum_a_, quantum_g_;
    Eigen::Matrix2d phi_v_[2], q_v_[2], p0_v_[2];  ///< the vertical channel's DC-free pairs
    // T1 strapdown and sums
    Ib0Track track_;                 ///< this method's own track (increment(): no shared one)
    Ib0Track::Pose pose_;            ///< the turn ib0 → body at the last increment
    Quat q_now_ = Quat::Identity();  ///< the same at the last step
    long seen_flushes_ = 0;          ///< the track's segments summed into the boxes
    Vec3 f_sum_1_ = Vec3::Zero();
    Eigen::Matrix3d m_ = Eigen::Matrix3d::Zero(), k_ = Eigen::Matrix3d::Zero();
    Vec3 box_v_ = Vec3::Zero();
    Eigen::Matrix3d box_m_ = Eigen::Matrix3d::Zero(), box_k_ = Eigen::Matrix3d::Zero(),
                    box_l_ = Eigen::Matrix3d::Zero();
    Eigen::Vector4d box_q_ = Eigen::Vector4d::Zero();
    Eigen::Matrix3d q_start_ = Eigen::Matrix3d::Identity();  ///< Q at the step's start
    long ticks_ = 0, steps_ = 0;
    // velocity filter
    Mat18 p_ = Mat18::Zero();
    Cols s_ = Cols::Zero();
    /// N, on and above its diagonal (normal_matrix())
    Eigen::Matrix<double, kParams, kParams> n_ = Eigen::Matrix<double, kParams, kParams>::Zero();
    Eigen::Matrix<double, kParams, 1> r_ = Eigen::Matrix<double, kParams, 1>::Zero();
    double c_ = 0.0;
    // centred Wahba fit of the boxcar V_ib0 against V_i0 (the Gauss-Newton start, as i0)
    Vec3 mean_b_ = Vec3::Zero(), mean_i_ = Vec3::Zero();
    Eigen::Matrix3d comoment_ = Eigen::Matrix3d::Zero();
    // vertical channel
    bool vertical_ = false;
    Quat q_e_r_ = Quat::Identity(), q_r_ = Quat::Identity(), e_nom_r_ = Quat::Identity();
    Eigen::Matrix3d m_r_ = Eigen::Matrix3d::Zero(), c_r_ = Eigen::Matrix3d::Identity();
    double t_r_ = 0.0;
    std::array<Vertical, kHypotheses> vert_{};
};

}  // namespace sinsalign
