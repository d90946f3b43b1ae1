// Frames and quaternions of the seed (section 1), the one place the turn convention lives.
// See docs/conventions.md.
//
// The seed's quaternion Λ = (λ0, λ1, λ2, λ3), scalar first, Hamilton product. "Frame B is frame A
// turned by Λ" means a vector's coordinates go A -> B as r_B = Λ̃ ∘ r_A ∘ Λ and back as
// r_A = Λ ∘ r_B ∘ Λ̃. The same four numbers in an Eigen::Quaterniond q are the rotation that maps
// B components to A components: r_A = q * r_B, r_B = q.conjugate() * r_A. Composition: if B is A
// turned by Λ1 and C is B turned by Λ2 (about B's axes), then C is A turned by Λ1 ∘ Λ2 = q1 * q2.
//
// Names: q_a_b turns frame a into frame b (frame b is frame a turned by q_a_b).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace sinsalign {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

/// Elementary turns X(a), Y(a), Z(a): (cos a/2, sin a/2 · axis).
inline Quat turn_x(double angle_rad) {
    return Quat(std::cos(0.5 * angle_rad), std::sin(0.5 * angle_rad), 0.0, 0.0);
}
inline Quat turn_y(double angle_rad) {
    return Quat(std::cos(0.5 * angle_rad), 0.0, std::sin(0.5 * angle_rad), 0.0);
}
inline Quat turn_z(double angle_rad) {
    return Quat(std::cos(0.5 * angle_rad), 0.0, 0.0, std::sin(0.5 * angle_rad));
}

/// r_B = Λ̃ ∘ r_A ∘ Λ: coordinates in frame b of a vector given in frame a, where q_a_b turns a
/// into b.
inline Vec3 to_turned(const Quat& q_a_b, const Vec3& r_a) { return q_a_b.conjugate() * r_a; }

/// r_A = Λ ∘ r_B ∘ Λ̃: coordinates in frame a of a vector given in frame b.
inline Vec3 to_base(const Quat& q_a_b, const Vec3& r_b) { return q_a_b * r_b; }

/// An angle wrapped into (−π, π] (values already there come back unchanged, bit for bit).
inline double wrap_pi(double a) noexcept {
    constexpr double pi = 3.14159265358979323846;
    if (a > -pi && a <= pi) return a;
    double r = std::remainder(a, 2.0 * pi);  // in [−π, π]
    if (r <= -pi) r += 2.0 * pi;
    return r;
}

/// The seed's S_α = Y(α_y) ∘ Z(α_z) ∘ X(α_x): turns the launch frame 0 into the instrument
/// frame 1; alpha_rad = (α_x, α_y, α_z). The printed order in (2) and (44) is the reverse; see
/// docs/conventions.md.
inline Quat body_turn(const Vec3& alpha_rad) {
    return turn_y(alpha_rad.y()) * turn_z(alpha_rad.z()) * turn_x(alpha_rad.x());
}

/// Tilt angles (α_x, α_z) of a body whose gravity direction in body axes is u (any length, must
/// not be zero): the exact inverse of the Z(α_z) ∘ X(α_x) part of body_turn, eq. (17):
/// α_x = atan2(-u_z, u_y), α_z = atan2(u_x cos α_x, u_y). Valid for |α_x|, |α_z| < 90°.
inline Eigen::Vector2d tilt_from_vertical(const Vec3& u_1) {
    const double ax = std::atan2(-u_1.z(), u_1.y());
    const double az = std::atan2(u_1.x() * std::cos(ax), u_1.y());
    return {ax, az};
}

/// The inverse of body_turn: (α_x, α_y, α_z) of S_α = Y(α_y) ∘ Z(α_z) ∘ X(α_x), for |α_x|,
/// |α_z| < 90°: the tilt from the vertical in body axes (17), then α_y from what is left.
inline Vec3 body_angles(const Quat& q_0_1) {
    const Eigen::Vector2d tilt = tilt_from_vertical(q_0_1.conjugate() * Vec3::UnitY());
    const Quat y = q_0_1 * (turn_z(tilt[1]) * turn_x(tilt[0])).conjugate();  // = Y(α_y)
    return {tilt[0], wrap_pi(2.0 * std::atan2(y.y(), y.w())), tilt[1]};
}

/// Rotation vector (axis times angle, rad) of a unit quaternion, taking the shorter of q, -q.
Vec3 rotation_vector(const Quat& q);

/// Unit quaternion of a rotation vector by the trigonometric functions (cos(a/2), sin(a/2)/a ·
/// θ, a = |θ|); below a = 1e-4 rad sin(a/2)/a by its series 1/2 − a²/48. from_rotation_vector's
/// path above 1e-4 rad.
Quat from_rotation_vector_trig(const Vec3& theta_rad);

/// Unit quaternion of a rotation vector (axis times angle, rad); exact for any angle. Below
/// |θ| = 1e-4 rad (every tick of a strapdown update: 0.1 rad/s at 1 kHz) inline and without
/// sqrt, sin or cos, by the series cos(a/2) = 1 − (h²/2 − h⁴/24) (h = a/2, the first term left
/// out h⁶/720 < 2e-29) and sin(a/2)/a = 1/2 − a²/48 (the next term a⁴/3840 < 3e-20, a fifth of
/// the half ulp of 0.5 − ε): from_rotation_vector_trig's series for k, its cos correctly
/// rounded, the same bits in 8e7 random vectors over 1e-20..1e-4 rad (tests/test_quaternion.cpp
/// checks the agreement). Above it from_rotation_vector_trig.
inline Quat from_rotation_vector(const Vec3& theta_rad) {
    const double a2 = theta_rad.squaredNorm();
    if (!(a2 < 1e-8)) return from_rotation_vector_trig(theta_rad);
    const double h2 = 0.25 * a2;
    const double w = 1.0 - (0.5 * h2 - h2 * h2 / 24.0);
    const double k = 0.5 - a2 / 48.0;
    return Quat(w, k * theta_rad.x(), k * theta_rad.y(), k * theta_rad.z());
}

/// Angle of the turn that takes q1 to q2 (rad, in [0, π]); q and -q are the same turn.
double turn_angle_between(const Quat& q1, const Quat& q2);

}  // namespace sinsalign
