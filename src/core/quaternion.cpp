#include "sinsalign/core/quaternion.hpp"

#include <algorithm>

namespace sinsalign {

Vec3 rotation_vector(const Quat& q_in) {
    Quat q = q_in;
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    const Vec3 v = q.vec();
    const double s = v.norm();
    if (s < 1e-12) return 2.0 * v;  // angle = 2·asin(s) ≈ 2s; error O(s³)
    const double angle = 2.0 * std::atan2(s, q.w());
    return v * (angle / s);
}

Quat from_rotation_vector_trig(const Vec3& theta_rad) {
    const double a = theta_rad.norm();
    const double h = 0.5 * a;
    double k;  // sin(a/2) / a
    if (a < 1e-4) {
        k = 0.5 - a * a / 48.0;  // series: sin(h)/a = 1/2 - a²/48 + O(a⁴)
    } else {
        k = std::sin(h) / a;
    }
    return Quat(std::cos(h), k * theta_rad.x(), k * theta_rad.y(), k * theta_rad.z());
}

double turn_angle_between(const Quat& q1, const Quat& q2) {
    const Quat d = q1.conjugate() * q2;
    const double s = d.vec().norm();
    return 2.0 * std::atan2(s, std::abs(d.w()));
}

}  // namespace sinsalign
