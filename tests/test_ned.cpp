// The attitude in NED (ned.hpp) against plain rotation matrices and hand-derived geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "sinsalign/core/earth.hpp"
#include "sinsalign/core/ned.hpp"
#include "sinsalign/core/units.hpp"

using namespace sinsalign;
using sinsalign::units::deg_to_rad;
using sinsalign::units::rad_to_deg;

namespace {

// Active rotation matrices, written out by hand (not from the quaternion code).
Eigen::Matrix3d rx(double a) {
    Eigen::Matrix3d m;
    m << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
    return m;
}
Eigen::Matrix3d ry(double a) {
    Eigen::Matrix3d m;
    m << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
    return m;
}
Eigen::Matrix3d rz(double a) {
    Eigen::Matrix3d m;
    m << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
    return m;
}
// Rows N, E, D of frame-3 components (x north, y up, z east).
Eigen::Matrix3d c_ned_3() {
    Eigen::Matrix3d m;
    m << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    return m;
}
// Body axes (columns) in NED for α = (α_x, α_y, α_z) at launch azimuth N, from the matrices:
// frame 0 = 3 turned by Y(−N), frame 1 = 0 turned by Y(α_y), Z(α_z), X(α_x) in turn.
Eigen::Matrix3d c_ned_1(double n, const Vec3& alpha) {
    return c_ned_3() * ry(-n) * ry(alpha.y()) * rz(alpha.z()) * rx(alpha.x());
}
Site site(double lat_deg, double n_deg) {
    return make_site(EarthConstants{}, deg_to_rad(lat_deg), deg_to_rad(n_deg));
}
Vec3 deg3(double x, double y, double z) { return {deg_to_rad(x), deg_to_rad(y), deg_to_rad(z)}; }
double azimuth_deg(const Vec3& v_ned) {
    double a = rad_to_deg(std::atan2(v_ned.y(), v_ned.x()));
    return a < 0 ? a + 360.0 : a;
}
double elevation_deg(const Vec3& v_ned) { return rad_to_deg(std::asin(-v_ned.z() / v_ned.norm())); }

}  // namespace

TEST(Ned, FrameThreeToNedIsAProperRotation) {
    EXPECT_NEAR(c_ned_3().determinant(), 1.0, 1e-15);
    const Eigen::Matrix3d m = q_ned_3().toRotationMatrix();
    EXPECT_LT((m - c_ned_3()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_NEAR(m.determinant(), 1.0, 1e-15);
}

TEST(Ned, AgreesWithPlainMatricesOverTheEnvelope) {
    for (double n : {-170.0, -30.0, 0.0, 30.0, 45.0, 135.0})
        for (const Vec3& a : {deg3(0, 0, 0), deg3(6, 9, 47), deg3(-20, -150, 10), deg3(25, 100, 60),
                              deg3(0, 0, 30), deg3(3, -4, 55)}) {
            const Quat q = q_ned_body(site(45.0, n), body_turn(a));
            EXPECT_LT((q.toRotationMatrix() - c_ned_1(deg_to_rad(n), a)).cwiseAbs().maxCoeff(),
                      1e-14)
                << "N " << n << " alpha " << a.transpose();
            EXPECT_GE(q.w(), 0.0);
            // v_NED = q v_body q*: the body's y1 in NED is the matrix's second column
            EXPECT_LT((q * Vec3::UnitY() - c_ned_1(deg_to_rad(n), a).col(1)).norm(), 1e-14);
        }
}

TEST(Ned, LevelBodyPointsItsX1AtTheLaunchAzimuth) {
    // α = 0 at N = 30°: x1 = x0 horizontal at azimuth 30°, y1 up
    const Quat q = q_ned_body(site(45.0, 30.0), body_turn(Vec3::Zero()));
    const Vec3 x1 = q * Vec3::UnitX(), y1 = q * Vec3::UnitY();
    EXPECT_NEAR(azimuth_deg(x1), 30.0, 1e-12);
    EXPECT_NEAR(elevation_deg(x1), 0.0, 1e-12);
    EXPECT_NEAR(elevation_deg(y1), 90.0, 1e-6);
    const Vec3 e = euler_ned_rad(q);
    EXPECT_NEAR(rad_to_deg(e[0]), 30.0, 1e-12);
    EXPECT_NEAR(rad_to_deg(e[1]), 0.0, 1e-12);
    EXPECT_NEAR(rad_to_deg(e[2]), -90.0, 1e-12);  // y1 (the body's right) is up: roll −90°
    const RocketAxis r = rocket_axis(q);
    EXPECT_NEAR(rad_to_deg(r.elevation_rad), 90.0, 1e-9);
    // vertical axis: the limit of a small tilt towards −x1
    EXPECT_NEAR(rad_to_deg(r.azimuth_rad), 210.0, 1e-9);
    EXPECT_NEAR(r.roll_rad, 0.0, 1e-12);
}

TEST(Ned, InclinedBodyAboutZ) {
    // α_z = 30° at N = 30°: x1 = cos30 x0 + sin30 up, y1 = −sin30 x0 + cos30 up
    const Quat q = q_ned_body(site(45.0, 30.0), body_turn(deg3(0, 0, 30)));
    const Vec3 x1 = q * Vec3::UnitX(), y1 = q * Vec3::UnitY();
    const double c = std::cos(deg_to_rad(30.0)), s = std::sin(deg_to_rad(30.0));
    EXPECT_LT((x1 - Vec3(c * c, c * s, -s)).norm(), 1e-15);
    EXPECT_LT((y1 - Vec3(-s * c, -s * s, -c)).norm(), 1e-15);
    const Vec3 e = euler_ned_rad(q);
    EXPECT_NEAR(rad_to_deg(e[0]), 30.0, 1e-12);
    EXPECT_NEAR(rad_to_deg(e[1]), 30.0, 1e-12);
    EXPECT_NEAR(rad_to_deg(e[2]), -90.0, 1e-12);
    const RocketAxis r = rocket_axis(q);
    EXPECT_NEAR(rad_to_deg(r.elevation_rad), 60.0, 1e-12);
    EXPECT_NEAR(rad_to_deg(r.azimuth_rad), 210.0, 1e-12);  // leans towards −x0
    EXPECT_NEAR(rad_to_deg(r.roll_rad), 0.0, 1e-12);
}

TEST(Ned, BodyAzimuthTurnsAboutUpTowardsWest) {
    // Y(α_y) is a right-hand turn about up: x1 at azimuth N − α_y
    const Quat q = q_ned_body(site(45.0, 30.0), body_turn(deg3(0, 20, 0)));
    EXPECT_NEAR(azimuth_deg(q * Vec3::UnitX()), 10.0, 1e-12);
    EXPECT_NEAR(rad_to_deg(euler_ned_rad(q)[0]), 10.0, 1e-12);
}

TEST(Ned, SeedCaseRocketAxisFromTheTruth) {
    // α(0) = (360, 540, 2820)′ = (6°, 9°, 47°), N = 45°. In frame 2 (x2, up, z2):
    // y1 = (−cos α_x sin α_z, cos α_x cos α_z, sin α_x), x1 = (cos α_z, sin α_z, 0); x2 is at
    // azimuth N − α_y, z2 90° east of it. Hence
    //   elevation = asin(cos α_x cos α_z),
    //   azimuth   = N − α_y + atan2(sin α_x, −cos α_x sin α_z),
    //   roll      = atan2(−cos α_z sin α_x, sin α_z)    (r = the upward normal to y1 in its
    //   vertical plane)
    const double ax = deg_to_rad(6.0), ay = deg_to_rad(9.0), az = deg_to_rad(47.0), n = 45.0;
    const Quat q = q_ned_body(site(45.0, n), body_turn({ax, ay, az}));
    const RocketAxis r = rocket_axis(q);
    const double el = rad_to_deg(std::asin(std::cos(ax) * std::cos(az)));
    const double azm = n - 9.0 + rad_to_deg(std::atan2(std::sin(ax), -std::cos(ax) * std::sin(az)));
    const double roll = rad_to_deg(std::atan2(-std::cos(az) * std::sin(ax), std::sin(az)));
    EXPECT_NEAR(rad_to_deg(r.elevation_rad), el, 1e-12);
    EXPECT_NEAR(rad_to_deg(r.azimuth_rad), azm, 1e-12);
    EXPECT_NEAR(rad_to_deg(r.roll_rad), roll, 1e-12);
    // the numbers of docs/cli.md
    EXPECT_NEAR(rad_to_deg(r.elevation_rad), 42.7080, 1e-4);
    EXPECT_NEAR(rad_to_deg(r.azimuth_rad), 207.8219, 1e-4);
    EXPECT_NEAR(rad_to_deg(r.roll_rad), -5.5673, 1e-4);
    // and from the matrix columns directly
    const Eigen::Matrix3d c = c_ned_1(deg_to_rad(n), {ax, ay, az});
    EXPECT_NEAR(elevation_deg(c.col(1)), el, 1e-12);
    EXPECT_NEAR(azimuth_deg(c.col(1)), azm, 1e-12);
}

TEST(Ned, EulerRoundTrip) {
    for (double yaw : {-179.0, -90.0, -10.0, 0.0, 33.0, 120.0, 180.0})
        for (double pitch : {-89.0, -45.0, 0.0, 12.0, 47.0, 89.9})
            for (double roll : {-179.5, -60.0, 0.0, 5.0, 90.0, 180.0}) {
                const Vec3 e = deg3(yaw, pitch, roll);
                const Quat q = q_ned_body_from_euler(e);
                const Eigen::Matrix3d m = rz(e[0]) * ry(e[1]) * rx(e[2]);
                EXPECT_LT((q.toRotationMatrix() - m).cwiseAbs().maxCoeff(), 1e-14);
                const Vec3 back = euler_ned_rad(q);
                EXPECT_NEAR(wrap_pi(back[0] - e[0]), 0.0, 1e-9)
                    << yaw << " " << pitch << " " << roll;
                EXPECT_NEAR(back[1], e[1], 1e-9);
                EXPECT_NEAR(wrap_pi(back[2] - e[2]), 0.0, 1e-9);
                EXPECT_LT(turn_angle_between(q_ned_body_from_euler(back), q), 1e-9);
            }
    // x1 vertical: roll folds into yaw, the turn is kept
    const Quat q = q_ned_body_from_euler(deg3(40, 90, 25));
    const Vec3 back = euler_ned_rad(q);
    EXPECT_NEAR(back[2], 0.0, 1e-15);
    EXPECT_LT(turn_angle_between(q_ned_body_from_euler(back), q), 1e-7);
}

TEST(Ned, RocketAxisRollSign) {
    // a positive turn about y1 itself adds to the roll (right-hand rule about y1)
    const Site st = site(45.0, 45.0);
    const Quat base = body_turn(deg3(0, 9, 47));
    for (double extra : {-30.0, -5.0, 0.0, 10.0, 100.0}) {
        const RocketAxis r = rocket_axis(q_ned_body(st, base * turn_y(deg_to_rad(extra))));
        EXPECT_NEAR(rad_to_deg(r.roll_rad), extra, 1e-12);
        EXPECT_NEAR(rad_to_deg(r.elevation_rad), 43.0, 1e-12);
        EXPECT_NEAR(rad_to_deg(r.azimuth_rad), 45.0 - 9.0 + 180.0, 1e-12);
    }
}

TEST(Ned, SeedTurnIsAnExactEulerSequence) {
    // X(−90°) ∘ Y(b) = Z(−b) ∘ X(−90°), X(−90°) ∘ Z(a) = Y(a) ∘ X(−90°): for S_α,
    // yaw = N − α_y, pitch = α_z, roll = α_x − 90° (|α_z| < 90°)
    for (double n : {-120.0, 0.0, 45.0, 170.0})
        for (const Vec3& a :
             {deg3(6, 9, 47), deg3(-20, -150, 10), deg3(25, 100, 60), deg3(0, 0, 0)}) {
            const Vec3 e = euler_ned_rad(q_ned_body(site(30.0, n), body_turn(a)));
            EXPECT_NEAR(wrap_pi(e[0] - (deg_to_rad(n) - a.y())), 0.0, 1e-12)
                << n << " " << a.transpose();
            EXPECT_NEAR(e[1], a.z(), 1e-12);
            EXPECT_NEAR(wrap_pi(e[2] - (a.x() - deg_to_rad(90.0))), 0.0, 1e-12);
        }
}
