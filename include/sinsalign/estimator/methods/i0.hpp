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

#include "sinsalign/estimator/methods/copyable.hpp"
#include "sinsalign/estimator/noise_chain.hpp"

namespace sinsalign {

/// V_i0(t): the integral of the specific force of a body at rest in i0 (frame 3 at t = 0), m/s.
Vec3 gravity_integral_i0(const Site& site, double t_s) noexcept;
/// The fit takes one sample of (V_ib0, V_i0) every kI0FitEvery ticks T1 (every T at the seed's
/// timing).
inline constexpr int kI0FitEvery = 50;

/// The random part of the i0 result (docs/methods.md, "σ of every method"): the covariance of
/// (δ_x, δ_y, δ_z, Δâ_y0) from the readings' white noise and Gauss-Markov biases, δ the small
/// turn of the end attitude (frame 3 at the end, rad: C_3←1 estimated = (I + [δ×]) C_3←1). The
/// fit of `samples` samples, one every sample_s from t = sample_s, linearised about the true
/// track (q_i0_ib0: the body at t = 0 in i0, whose axes carry `noise`): the turn's error
/// θ = M⁻¹ Σ [ũ_n×] δV_n (ũ the time-centered V_i0, M = Σ [ũ×]ᵀ[ũ×]), the scale's Σ ũ·δV / Σ|ũ|²,
/// δV_n the velocity track's noise (the accelerometers' random walk plus Σ ψ × ΔV_i0 of the
/// gyros' angle error ψ), δ = ψ(t_end) − θ. One pass over the samples, O(samples).
Eigen::Matrix4d i0_noise_covariance(const Site& site, const Quat& q_i0_ib0, double sample_s,
                                    long samples, const ReadingNoise& noise);
/// The covariance of (α_x, α_y, α_z, ε_x3, ε_y3, Δa_y0) (MethodEstimate's order) of an attitude
/// α from one of (δ, Δâ_y0) as i0_noise_covariance gives it: dα = K⁻¹ C_0←3 δ with K the turns
/// of S_α = Y(α_y) ∘ Z(α_z) ∘ X(α_x) (δ_0 = Y Z x dα_x + y dα_y + Y z dα_z); ε̂_3 (not estimated)
/// has none.
Eigen::Matrix<double, 6, 6> i0_alpha_covariance(const Site& site, const Vec3& alpha_rad,
                                                const Eigen::Matrix4d& covariance);

/// Wahba's problem by SVD: the rotation R maximising tr(Rᵀ B) (B = Σ b iᵀ of vector pairs).
Eigen::Matrix3d wahba_rotation(const Eigen::Matrix3d& b) noexcept;

class I0Alignment final : public CopyableMethod<I0Alignment> {
  public:
    /// t1_s: the sensor tick T1; the fit takes one sample of (V_ib0, V_i0) every fit_every ticks
    /// (50: every T).
    I0Alignment(const Site& site, double t1_s, int fit_every = kI0FitEvery);

    std::string_view name() const noexcept override { return "i0"; }
    TimeLine time_line() const noexcept override { return TimeLine::last_estimate; }
    bool wants_increments() const noexcept override { return true; }
    AttitudeInstant attitude_instant() const noexcept override {
        return AttitudeInstant::last_sample;
    }

    void increment(const Array6& delta) noexcept override;
    bool wants_ib0_track() const noexcept override { return true; }
    void increment_with_ib0(const Array6& delta, const Ib0Track& track) noexcept override;
    /// Ignores the coarse solution (the method needs none).
    void start(const AnalyticSolution&) noexcept override {}
    void step(const RateSample&) noexcept override {}
    /// The attitude at the last increment; ε̂_3 = 0; no covariance.
    MethodEstimate estimate() const noexcept override;

    /// The attitude at the last increment as a coarse solution for the other methods: β and S_β
    /// of it, a_n = g + Δâ_y0, ε̂_3 = 0, Ω_9 = Ω_3 (the nominal Earth rate) and Ω_8 consistent
    /// with it.
    AnalyticSolution solution() const noexcept;
    /// The random part of estimate() from the readings' noise (i0_noise_covariance about this
    /// record's fit, mapped by i0_alpha_covariance); zero before three fit samples. At the end
    /// only (O(samples)).
    Eigen::Matrix<double, 6, 6> noise_covariance(const ReadingNoise& noise) const;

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
    void after_tick(const Ib0Track& track) noexcept;
    void fit_sample(const Vec3& v_b) noexcept;  ///< one sample of the fit (V_ib0 now)

    Ib0Track track_;       ///< this method's own track (increment(): no shared one)
    Ib0Track::Pose pose_;  ///< the attitude at the last increment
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
