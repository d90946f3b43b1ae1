#include "sinsalign/estimator/observers.hpp"

#include <cmath>

namespace sinsalign {

ObserverGains design_observer_gains(const ObserverDesign& d, double g) {
    ObserverGains k;
    // Leveling: (s + ω)(s² + ω s + ω²) = s³ + 2ω s² + 2ω² s + ω³ = s³ + g L_q̈ s² + g L_q̇ s + g L_q.
    const double wl = d.leveling_bandwidth_radps;
    k.l_qdd = 2.0 * wl / g;
    k.l_qd = 2.0 * wl * wl / g;
    k.l_q = wl * wl * wl / g;
    k.yaw_rate = wl;
    const double wv = d.vertical_bandwidth_radps;
    k.k_vdot = 2.0 * d.vertical_damping * wv;
    k.k_v = wv * wv;
    const double wa = d.azimuth_bandwidth_radps;
    k.k_alpha_rate = 2.0 * d.azimuth_damping * wa;
    k.k_alpha = wa * wa;
    const double we = d.drift_bandwidth_radps;
    k.k_omega = 2.0 * d.drift_damping * we;
    k.k_theta = we * we;
    return k;
}

void LevelingObserver::start(const Quat& p_2_1, double delta_ay0) noexcept {
    p_ = p_2_1;
    dv_.setZero();
    q_.setZero();
    vdot_.setZero();
    delta_ay0_ = delta_ay0;
}

Eigen::Vector2d LevelingObserver::tilt() const noexcept {
    // the vertical y2 in body coordinates
    return tilt_from_vertical(to_turned(p_, Vec3::UnitY()));
}

void LevelingObserver::step(const Site& s, const Vec3& a_1, const ObserverGains& k,
                            double step_period_s) noexcept {
    // (31): absolute acceleration from the accelerometers, in frame 2 (read: a_2 = P ∘ a_1 ∘ P̃).
    const Vec3 a_2 = to_base(p_, a_1) - Vec3(0.0, delta_ay0_, 0.0);
    const Vec3 vdot_abs = a_2 + s.gravitation_0;
    // velocity with the rotating Earth: V̇_0 = V̇_0^a − Ω_0 × V_0, V_0 = V_0^H + ΔV_0
    vdot_ = vdot_abs - s.omega_0.cross(s.velocity_0 + dv_);
    dv_ += vdot_ * step_period_s;
    // (32): the horizontal channels. A tilt error θ (about frame-2 axes, P ← exp(θ)∘P) gives
    // V̇_x = −g θ_z, V̇_z = g θ_x, so q̈ = (V̇_z, ·, −V̇_x) is +g θ and η = −(L_q̈ q̈ + L_q̇ q̇ + L_q q)
    // closes s³ + g L_q̈ s² + g L_q̇ s + g L_q. The y channel (the seed's d_31) keeps P free of a
    // turn about the vertical: for P = Y(ψ) ∘ Z(α_z) ∘ X(α_x), 2(p0 p2 − p1 p3) = sin ψ cos α_z.
    const double p0 = p_.w(), p1 = p_.x(), p2 = p_.y(), p3 = p_.z();
    const double yaw = 2.0 * (p0 * p2 - p1 * p3);
    const Vec3 qdd(vdot_.z(), 0.0, -vdot_.x());
    const Vec3 qd(dv_.z(), 0.0, -dv_.x());
    q_ += qd * step_period_s;
    Vec3 eta = -(k.l_qdd * qdd + k.l_qd * qd + k.l_q * q_);
    eta.y() = -k.yaw_rate * yaw;
    // (34): vertical accelerometer error
    delta_ay0_ += (k.k_vdot * vdot_.y() + k.k_v * dv_.y()) * step_period_s;
    // (30): P turned by η about frame-2 axes over the step
    p_ = from_rotation_vector(eta * step_period_s) * p_;
    p_.normalize();
}

void AzimuthObserver::start(const Quat& lambda_3_4, const Eigen::Vector2d& eps5) noexcept {
    lambda_ = lambda_3_4;
    sigma_.setZero();
    theta_.setZero();
    eps5_ = eps5;
    omega5_.setZero();
}

double AzimuthObserver::azimuth() const noexcept {
    const double l0 = lambda_.w(), l1 = lambda_.x(), l2 = lambda_.y(), l3 = lambda_.z();
    // (37): for Λ = Y(ψ), R_13 = sin ψ, R_11 = cos ψ (R maps frame-4 to frame-3 coordinates)
    const double r13 = 2.0 * (l1 * l3 + l0 * l2);
    const double r11 = l0 * l0 + l1 * l1 - l2 * l2 - l3 * l3;
    return std::atan2(r13, r11);
}

void AzimuthObserver::step(const Site& s, const Vec3& omega_1, const Quat& p_2_1,
                           const ObserverGains& k, double step_period_s) noexcept {
    // (36): Ω_2 = P ∘ Ω_1 ∘ P̃, Ω_4 = S_N ∘ Ω_2 ∘ S̃_N, Ω_5 = Λ ∘ Ω_4 ∘ Λ̃ − ε̂_5 (frame 3)
    const Vec3 omega_2 = to_base(p_2_1, omega_1);
    const Vec3 omega_4 = to_base(s.q_3_0, omega_2);
    omega5_ = to_base(lambda_, omega_4) - Vec3(eps5_.x(), eps5_.y(), 0.0);
    // σ̇: the x and z channels keep Λ a turn about the vertical (R_23 = −e_x, R_21 = e_z for a
    // small turn e about frame-4 axes after Y(ψ)); the y channel is the gyrocompass: for
    // Λ = Y(α_y + δ), Ω_z5 = −Ω cos(φ+μ) sin δ.
    const double l0 = lambda_.w(), l1 = lambda_.x(), l2 = lambda_.y(), l3 = lambda_.z();
    const double r23 = 2.0 * (l2 * l3 - l0 * l1);
    const double r21 = 2.0 * (l1 * l2 + l0 * l3);
    const Vec3 sigma_dot(-r23, -omega5_.z() / s.omega_north(), r21);
    sigma_ += sigma_dot * step_period_s;
    // (35)
    const Vec3 omega = -(k.k_alpha_rate * sigma_dot + k.k_alpha * sigma_);
    // (38): the drift projections on the meridian plane
    const Eigen::Vector2d d_omega(omega5_.x() - s.omega_north(), omega5_.y() - s.omega_up());
    theta_ += d_omega * step_period_s;
    eps5_ += (k.k_omega * d_omega + k.k_theta * theta_) * step_period_s;
    lambda_ = lambda_ * from_rotation_vector(omega * step_period_s);
    lambda_.normalize();
}

}  // namespace sinsalign
