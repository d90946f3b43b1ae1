// Inertial-frame ("i0") coarse alignment on a swaying base (issue 11, docs/methods.md): the body
// attitude is integrated at T1 from the angle increments relative to the body-inertial frame ib0
// (the body frame frozen at t = 0), with a coning correction; the velocity increments, sculling
// corrected, are rotated into ib0 and summed, V_ib0(t). Gravity's motion in the Earth-inertial
// frame i0 (frame 3 frozen at t = 0) is known in closed form:
//     f_i0(t) = f_∥ + f_⊥ cos Ωt + (e × f_⊥) sin Ωt,   f_0 = (0, g, 0) (frame 3), e = Ω_3/Ω,
//     V_i0(t) = f_∥ t + f_⊥ sin(Ωt)/Ω + (e × f_⊥)(1 − cos Ωt)/Ω.
// The constant turn C (i0 → ib0) is the best fit of V_ib0(t) = C V_i0(t) + b over the whole
// record — Wahba's problem on the time-centered vectors (the offset b absorbs the mean velocity
// A cos Φ/ω of a harmonic sway started at phase Φ, which a two-time double-vector (TRIAD)
// solution reads as attitude), solved by SVD: the many-vector generalisation of the
// double-vector solution. The attitude at t is then frame 3(t) → 1:
//     q_3_1(t) = q_3(t)_i0 ∘ q_i0_ib0 ∘ q_ib0_1(t).
// It estimates the attitude only (ε̂_3 = 0); Δâ_y0 is the least-squares scale of the fit, |a| − g.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string_view>

#include "sinsalign/estimator/method.hpp"

namespace sinsalign {

/// V_i0(t): the integral of the specific force of a body at rest in i0 (frame 3 at t = 0), m/s.
Vec3 gravity_integral_i0(const Site& site, double t_s) noexcept;
/// Wahba's problem by SVD: the rotation R maximising tr(Rᵀ B) (B = Σ b iᵀ of vector pairs).
Eigen::Matrix3d wahba_rotation(const Eigen::Matrix3d& b) noexcept;

class I0Alignment final : public AlignmentMethod {
  public:
    /// t1_s: the sensor tick T1; the fit takes one sample of (V_ib0, V_i0) every fit_every ticks
    /// (50: every T).
    I0Alignment(const Site& site, double t1_s, int fit_every = 50);

    std::string_view name() const noexcept override { return "i0"; }
    TimeLine time_line() const noexcept override { return TimeLine::last_estimate; }
    bool wants_increments() const noexcept override { return true; }
    AttitudeInstant attitude_instant() const noexcept override {
        return AttitudeInstant::last_sample;
    }

    void increment(const Array6& delta) noexcept override;
    /// Ignores the coarse solution (the method needs none).
    void start(const AnalyticSolution&) noexcept override {}
    void step(const RateSample&) noexcept override {}
    /// The attitude at the last increment; ε̂_3 = 0; no covariance.
    MethodEstimate estimate() const noexcept override;
    std::unique_ptr<AlignmentMethod> clone() const override {
        return std::make_unique<I0Alignment>(*this);
    }

    /// The attitude at the last increment as a coarse solution for the other methods: β and S_β
    /// of it, a_n = g + Δâ_y0, ε̂_3 = 0, Ω_9 = Ω_3 (the nominal Earth rate) and Ω_8 consistent
    /// with it.
    AnalyticSolution solution() const noexcept;

    /// q_0_1 at the last increment (frame 0 → body).
    Quat attitude() const noexcept;
    double time_s() const noexcept { return static_cast<double>(ticks_) * t1_s_; }
    /// V_i0(t): the integral of gravity's specific force in i0 (frame 3 at t = 0), m/s.
    Vec3 gravity_integral_i0(double t_s) const noexcept;

  private:
    Site site_;
    double t1_s_;
    int fit_every_;
    Vec3 axis_i0_;  ///< e
    Quat q_ib0_1_ = Quat::Identity();
    Vec3 dtheta_prev_ = Vec3::Zero(), dv_prev_ = Vec3::Zero();
    Vec3 v_ib0_ = Vec3::Zero();
    long ticks_ = 0;
    // Welford's running means and co-moment of the fit samples
    long n_ = 0;
    Vec3 mean_b_ = Vec3::Zero(), mean_i_ = Vec3::Zero();
    Eigen::Matrix3d comoment_ = Eigen::Matrix3d::Zero();  ///< Σ (V_b − m_b)(V_i − m_i)ᵀ
    double ss_i_ = 0.0;                                   ///< Σ |V_i − m_i|²
};

/// The i0 solution as a coarse start for kalman or luenberger (I0Alignment::solution()).
AnalyticSolution i0_coarse_solution(const I0Alignment& i0) noexcept;

}  // namespace sinsalign
