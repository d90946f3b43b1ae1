// The onboard strapdown of the flight (seed, section 6): what a flight computer runs after the
// alignment. The gravitation model of frame i, the compensation of the readings with M_α and ε̂_1,
// and the strapdown integration of attitude, velocity and position at T1. The flight's truth and
// its error budget are on the simulation side (sim/flight.hpp). docs/navigation.md.
//
// Frame i: the launch frame 0 frozen at the end of the alignment (x_i at the launch azimuth, y_i
// up along the plumb line, z_i completes). It is inertial: the Earth turns in it about the axis
// Ω_0/|Ω_0|, its centre is at −R_0 from the launch point, R_0 = (0, radius, 0) in frame 7.
// Positions are displacements p_i from the launch point at the fix; velocities are inertial
// (at the fix the launcher moves with V_0^H = Ω × R_0).
//
// Per-tick code (Strapdown::step, the compensator) allocates nothing, throws nothing and is
// deterministic.
#pragma once

#include <Eigen/Core>

#include "sinsalign/core/earth.hpp"
#include "sinsalign/core/quaternion.hpp"
#include "sinsalign/estimator/readings.hpp"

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

}  // namespace sinsalign
