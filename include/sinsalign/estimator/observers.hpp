// Luenberger observers of sections 4-5: leveling with the vertical accelerometer error
// (30)-(34) and azimuth with the drift projections (35)-(38). docs/observers.md derives the
// loops, the feedback signs and the gains.
//
// Frames (docs/conventions.md): frame 2 is the launch frame 0 turned about the vertical by the
// body's azimuth α_y; the body is frame 2 turned by P ≈ Z(α_z) ∘ X(α_x). Frame 4 is frame 2 turned
// by Y(N) (that is frame 3 turned by Y(α_y)); Λ ≈ Y(α_y) turns frame 3 into frame 4.
#pragma once

#include "sinsalign/core/earth.hpp"
#include "sinsalign/core/quaternion.hpp"
#include "sinsalign/estimator/config.hpp"

namespace sinsalign {

/// Gains of the observers, each from stated closed-loop poles (docs/observers.md):
///  leveling, per horizontal channel: s³ + g L_q̈ s² + g L_q̇ s + g L_q = (s + ω)(s² + ω s + ω²)
///    (a third-order Butterworth of bandwidth ω_L);
///  vertical error (34): s² + K_V̇ s + K_V = s² + 2ζω s + ω²;
///  azimuth (35)-(36), with σ̇_y normalised by Ω cos(φ+μ): s² + K_α̇ s + K_α = s² + 2ζω s + ω²;
///  drift (38): s² + K_Ω s + K_θ = s² + 2ζω s + ω².
struct ObserverGains {
    double l_qdd = 0, l_qd = 0, l_q = 0;   ///< L_q̈ (s), L_q̇ (1/s... see docs), L_q, horizontal
    double yaw_rate = 0;                   ///< first-order gain of P's yaw-keeping channel (d_31)
    double k_vdot = 0, k_v = 0;            ///< K_V̇ (1/s), K_V (1/s²) of (34)
    double k_alpha_rate = 0, k_alpha = 0;  ///< K_α̇ (1/s), K_α (1/s²) of (36)
    double k_omega = 0, k_theta = 0;       ///< K_Ω (1/s), K_θ (1/s²) of (38)
};

/// Gains from the closed-loop design; g is the site's gravity.
ObserverGains design_observer_gains(const ObserverDesign& d, double g_mps2);

/// Leveling (30)-(33) and vertical accelerometer error (34). A value type: the site and the gains
/// are passed to every step, so a copy is as good as the original.
class LevelingObserver {
  public:
    LevelingObserver() = default;
    /// Starts from the tilt quaternion p_2_1 (from identity or a coarse solution) and an initial
    /// vertical error estimate.
    void start(const Quat& p_2_1, double delta_ay0_mps2) noexcept;
    /// One step of length T with the filtered specific force a_1^Φ (body, m/s²).
    void step(const Site& site, const Vec3& a_1, const ObserverGains& k,
              double step_period_s) noexcept;

    const Quat& p() const noexcept { return p_; }
    /// (33): α̂_x, α̂_z from P's vertical, exact for the turn order of body_turn().
    Eigen::Vector2d tilt() const noexcept;
    double delta_ay0() const noexcept { return delta_ay0_; }  ///< Δâ_y0 (34)
    const Vec3& delta_v() const noexcept { return dv_; }      ///< ΔV_0 = V_0 − V_0^H

  private:
    Quat p_ = Quat::Identity();
    Vec3 dv_ = Vec3::Zero();
    Vec3 q_ = Vec3::Zero();
    Vec3 vdot_ = Vec3::Zero();
    double delta_ay0_ = 0.0;
};

/// Azimuth (35)-(37) and the drift projections on the meridian plane (38).
class AzimuthObserver {
  public:
    AzimuthObserver() = default;
    void start(const Quat& lambda_3_4, const Eigen::Vector2d& eps5_radps) noexcept;
    /// One step with the filtered rate Ω_1^Φ (body, rad/s) and the current tilt P.
    void step(const Site& site, const Vec3& omega_1, const Quat& p_2_1, const ObserverGains& k,
              double step_period_s) noexcept;

    const Quat& lambda() const noexcept { return lambda_; }
    double azimuth() const noexcept;                                ///< α̂_y (37)
    const Eigen::Vector2d& eps5() const noexcept { return eps5_; }  ///< ε̂_x5, ε̂_y5 (38), rad/s

  private:
    Quat lambda_ = Quat::Identity();
    Vec3 sigma_ = Vec3::Zero();
    Eigen::Vector2d theta_ = Eigen::Vector2d::Zero();
    Eigen::Vector2d eps5_ = Eigen::Vector2d::Zero();
    Vec3 omega5_ = Vec3::Zero();
};

}  // namespace sinsalign
