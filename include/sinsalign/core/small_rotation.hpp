// The exponential and logarithm maps of quaternion.hpp (from_rotation_vector, rotation_vector)
// for the small rotations of a per-tick update, by their series: no trigonometric function, no
// square root. Below the thresholds the first term left out is under 1e-26 of the result (full
// double precision); above them they call the general maps. Same meaning, not the same last bits
// as the general maps: for new per-tick code (the sway compensator), not to replace the general
// maps where results are pinned by golden files.
#pragma once

#include "sinsalign/core/quaternion.hpp"

namespace sinsalign {

/// exp(θ/2) as a unit quaternion, for |θ| < 1e-4 rad by the series
/// cos(a/2) = 1 − a²/8 + a⁴/384, sin(a/2)/a = 1/2 − a²/48 + a⁴/3840; from_rotation_vector above.
inline Quat exp_small_rotation(const Vec3& theta_rad) noexcept {
    const double a2 = theta_rad.squaredNorm();
    if (!(a2 < 1e-8)) return from_rotation_vector(theta_rad);
    const double w = 1.0 - a2 / 8.0 * (1.0 - a2 / 48.0);
    const double k = 0.5 - a2 / 48.0 * (1.0 - a2 / 80.0);
    return Quat(w, k * theta_rad.x(), k * theta_rad.y(), k * theta_rad.z());
}

/// The rotation vector of a unit quaternion (the shorter of the two), for an angle below 2e-3 rad
/// by 2 v/w · atan(x)/x, x = |v|/w, atan(x)/x = 1 − x²/3 + x⁴/5 − x⁶/7 + x⁸/9; rotation_vector
/// above.
inline Vec3 log_small_rotation(const Quat& q) noexcept {
    const double w = q.w() < 0.0 ? -q.w() : q.w();
    const Vec3 v = q.w() < 0.0 ? Vec3(-q.vec()) : Vec3(q.vec());
    const double s2 = v.squaredNorm();
    if (!(s2 < 1e-6 * w * w)) return rotation_vector(q);
    const double x2 = s2 / (w * w);
    const double f = 1.0 - x2 * (1.0 / 3.0 - x2 * (1.0 / 5.0 - x2 * (1.0 / 7.0 - x2 / 9.0)));
    return v * (2.0 * f / w);
}

/// q scaled back to unit norm by one Newton step, (3 − |q|²)/2, when |q|² is within 1e-8 of 1
/// (the error is then (3/8)(|q|² − 1)², below 4e-17); q.normalized() otherwise.
inline Quat renormalized_small(const Quat& q) noexcept {
    const double n2 = q.squaredNorm();
    const double d = n2 - 1.0;
    if (!(d < 1e-8 && d > -1e-8)) return q.normalized();
    Quat out = q;
    out.coeffs() *= 0.5 * (3.0 - n2);
    return out;
}

}  // namespace sinsalign
