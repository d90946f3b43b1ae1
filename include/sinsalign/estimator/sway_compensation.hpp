// Sway compensation, estimator side (issue 12): turns the 1 kHz increments of a swaying sensor
// block into the readings of a body that does not sway, so the seed's Prefilter and observers
// (which average body-axis rates) never see the sway's rotation. docs/sway.md derives the scheme.
//
// Why not a literally frozen frame: a frame frozen in inertial space sees gravity turn with the
// Earth (2.5° in 600 s), so its readings are not a static body's; a frame frozen to the Earth
// needs the Earth rate in its own axes to be kept, which is what the alignment is to find
// (an error δΩ turns it by δΩ·t). Instead the readings are expressed in a frame D that starts as
// the body at t = 0 and is pulled towards the body by a second-order loop on SO(3):
//
//   D's inertial rate (D axes) = b,   ḃ = 2k (k e − b),   e = log(q_D_1),   k = 1/τ,
//
// where q_D_1 (D turned into the body) is kept at T1 from the gyros (two-sample coning
// correction) and D's own turn. For small e, D follows the body through the Butterworth low-pass
// T(s) = 2k²/(s² + 2ks + 2k²) (ω_n = √2/τ): it tracks the body's slow motion (the Earth rate, the
// drifts) and rejects the sway, leaving D a residual sway of ≈ 2/(ωτ)² of it, in phase (a
// first-order loop would leave 1/(ωτ) in quadrature, which rectifies against the lever-arm
// acceleration: k·a²ωr). In steady state D is fixed to the Earth, turned from the body's mean
// attitude by ē ≈ τ·Ω_D (plus τ times the drift). The output is EXACTLY the motion of the rigid
// frame D: gyro = ∫ b dt (its rate), accelerometer = ∫ C_D_1 f_1 dt (the velocity increments
// turned into D with the rotation and two-sample sculling corrections). A body's readings in an
// Earth-fixed frame average to the Earth rate and the specific force exactly (the sensor point's
// velocity in an Earth-fixed frame is bounded), so the rectified coning and lever-arm terms of the
// raw readings do not appear; what remains is the rectification of D's own residual sway (≈ 2/(ωτ)²
// of the raw lever-arm term, its square of the raw coning) and the algorithms' errors
// (docs/sway.md).
//
// The observers then estimate D's attitude q_0_D and the errors in D axes; mean_body_attitude()
// turns q_0_D into the body's mean attitude by the mean of e over [mean_from_s, now]
// (q_0_1m = q_0_D ∘ exp(ē)). Start the mean after D has settled (≈ 10τ).
#pragma once

#include <Eigen/Core>

#include "sinsalign/core/quaternion.hpp"
#include "sinsalign/estimator/readings.hpp"

namespace sinsalign {

struct SwayCompensatorParams {
    /// τ = 1/k of D's loop (s). Residual sway ≈ 2/(2πfτ)² of the sway at f; D's start transient
    /// decays as e^{−t/τ}. Infinity: D stays frozen in inertial space (k = 0).
    double time_constant_s = 10.0;
    /// The mean of the body's attitude relative to D (for mean_body_attitude) starts here (s).
    double mean_from_s = 60.0;
};

/// Per tick: no allocation, no exception. Copyable.
class SwayCompensator {
  public:
    /// Throws std::invalid_argument for t1_s <= 0 or τ <= 0 (or NaN).
    SwayCompensator(const SwayCompensatorParams& p, double t1_s);

    /// Consumes one T1 tick's increments as read (dθ rad, dv m/s, body axes) and returns the
    /// cumulative readings in D (gyro rad, accel m/s) at the tick's end: feed them to
    /// Prefilter::tick as if they were the body's.
    const Array6& tick(const Array6& increment) noexcept;

    const Array6& cumulative() const noexcept { return out_; }
    /// The last tick's increments in D.
    const Array6& increment_in_frame() const noexcept { return inc_; }
    long ticks() const noexcept { return n_; }
    double time_s() const noexcept { return static_cast<double>(n_) * t1_s_; }
    /// q_D_1: D turned into the body, now.
    const Quat& body_in_frame() const noexcept { return m_; }
    /// e = log(q_D_1), now (rad).
    const Vec3& body_rotation() const noexcept { return e_; }
    /// Mean of e over the ticks at or after mean_from_s (zero before the first).
    Vec3 mean_body_rotation() const noexcept;
    long mean_count() const noexcept { return mean_n_; }
    /// q_D_1m = exp(ē): D turned into the body's mean attitude.
    Quat frame_to_mean_body() const noexcept;
    /// q_0_1m = q_0_D ∘ q_D_1m: the body's mean attitude from an estimate of D's.
    Quat mean_body_attitude(const Quat& q_0_D) const noexcept;
    /// A vector estimated in D axes (a drift, a bias) in the mean body axes.
    Vec3 to_mean_body(const Vec3& v_D) const noexcept;

  private:
    double t1_s_;
    double k_;               // 1/τ
    double lag_gain_;        // 1 − e^{−2k T1}
    Vec3 b_ = Vec3::Zero();  // D's inertial rate, D axes
    long mean_from_tick_;
    long n_ = 0;
    Quat m_ = Quat::Identity();
    Vec3 e_ = Vec3::Zero();
    Vec3 dth_prev_ = Vec3::Zero(), dv_prev_ = Vec3::Zero();
    Array6 sum_ = Array6::Zero(), comp_ = Array6::Zero();
    Array6 out_ = Array6::Zero(), inc_ = Array6::Zero();
    Vec3 e_sum_ = Vec3::Zero(), e_comp_ = Vec3::Zero();
    long mean_n_ = 0;
};

}  // namespace sinsalign
