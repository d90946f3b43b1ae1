#include "sinsalign/core/ned.hpp"

#include <algorithm>
#include <cmath>

namespace sinsalign {

namespace {
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
constexpr double kVerticalTolerance = 1e-12;

double azimuth_of(const Vec3& v_ned) {
    double a = std::atan2(v_ned.y(), v_ned.x());
    if (a < 0.0) a += kTwoPi;
    if (a >= kTwoPi) a -= kTwoPi;
    return a;
}
}  // namespace

Quat q_ned_3() {
    const double h = std::sqrt(0.5);
    return Quat(h, -h, 0.0, 0.0);  // X(−90°): y3 (up) -> −D, z3 (east) -> E
}

Quat q_ned_body(const Site& site, const Quat& q_0_1) {
    Quat q = q_ned_3() * site.q_3_0 * q_0_1;
    q.normalize();
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    return q;
}

Vec3 euler_ned_rad(const Quat& q_ned_body) {
    const Eigen::Matrix3d r = q_ned_body.normalized().toRotationMatrix();
    const double s = std::clamp(-r(2, 0), -1.0, 1.0);
    if (std::abs(s) > 1.0 - kVerticalTolerance) {  // x1 vertical: yaw and roll share one axis
        const double pitch = std::copysign(0.5 * 3.14159265358979323846, s);
        return {wrap_pi(std::atan2(-r(0, 1), r(1, 1))), pitch, 0.0};
    }
    const double yaw = std::atan2(r(1, 0), r(0, 0));
    const double pitch = std::asin(s);
    const double roll = std::atan2(r(2, 1), r(2, 2));
    return {wrap_pi(yaw), pitch, wrap_pi(roll)};
}

Vec3 euler_ned_difference_rad(const Quat& q_ned_estimate, const Quat& q_ned_truth) {
    const Vec3 d = euler_ned_rad(q_ned_estimate) - euler_ned_rad(q_ned_truth);
    return {wrap_pi(d[0]), wrap_pi(d[1]), wrap_pi(d[2])};
}

Eigen::Matrix3d euler_ned_jacobian(const Site& site, const Vec3& alpha_rad) {
    constexpr double h = 1e-6;
    Eigen::Matrix3d j;
    for (int k = 0; k < 3; ++k) {
        Vec3 plus = alpha_rad, minus = alpha_rad;
        plus[k] += h;
        minus[k] -= h;
        j.col(k) = euler_ned_difference_rad(q_ned_body(site, body_turn(plus)),
                                            q_ned_body(site, body_turn(minus))) /
                   (2.0 * h);
    }
    return j;
}

Quat q_ned_body_from_euler(const Vec3& ypr) {
    return turn_z(ypr[0]) * turn_y(ypr[1]) * turn_x(ypr[2]);
}

RocketAxis rocket_axis(const Quat& q_ned_body) {
    const Quat q = q_ned_body.normalized();
    const Vec3 y1 = q * Vec3::UnitY();
    const Vec3 x1 = q * Vec3::UnitX();
    const Vec3 up(0.0, 0.0, -1.0);
    RocketAxis a;
    const double horizontal = std::hypot(y1.x(), y1.y());
    a.elevation_rad = std::atan2(-y1.z(), horizontal);
    if (horizontal < kVerticalTolerance) {
        // the limit of a small tilt towards −x1 (y1 up) or towards +x1 (y1 down): roll 0
        a.azimuth_rad = azimuth_of(y1.z() < 0.0 ? Vec3(-x1) : x1);
        a.roll_rad = 0.0;
        return a;
    }
    a.azimuth_rad = azimuth_of(y1);
    const Vec3 r = (up - up.dot(y1) * y1).normalized();
    a.roll_rad = std::atan2(r.cross(x1).dot(y1), r.dot(x1));
    return a;
}

}  // namespace sinsalign
