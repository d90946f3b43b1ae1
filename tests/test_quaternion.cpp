// Identities of quaternion algebra and the frame conventions of docs/conventions.md, over
// identity, near-identity, random and 180° turns.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "sinsalign/core/quaternion.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;

namespace {

std::vector<Quat> sample_turns() {
    std::vector<Quat> out;
    out.push_back(Quat::Identity());
    out.push_back(from_rotation_vector(Vec3(1e-8, -2e-8, 3e-9)));
    out.push_back(from_rotation_vector(Vec3(1e-5, 0.0, -1e-5)));
    out.push_back(turn_x(M_PI));
    out.push_back(turn_y(M_PI));
    out.push_back(turn_z(-M_PI));
    out.push_back(from_rotation_vector(M_PI * Vec3(1, 1, 1).normalized()));
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 50; ++i) {
        Quat q(u(rng), u(rng), u(rng), u(rng));
        q.normalize();
        out.push_back(q);
    }
    return out;
}

Vec3 random_vec(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-10.0, 10.0);
    return {u(rng), u(rng), u(rng)};
}

// The seed's r_B = Λ̃ ∘ r_A ∘ Λ written with explicit Hamilton products of pure quaternions.
Vec3 seed_projection(const Quat& l, const Vec3& r) {
    const Quat p(0.0, r.x(), r.y(), r.z());
    const Quat out = l.conjugate() * p * l;
    return out.vec();
}

}  // namespace

TEST(Quaternion, HamiltonUnits) {
    const Quat i(0, 1, 0, 0), j(0, 0, 1, 0), k(0, 0, 0, 1);
    EXPECT_EIGEN_NEAR((i * i).coeffs(), Quat(-1, 0, 0, 0).coeffs(), 0.0);
    EXPECT_EIGEN_NEAR((j * j).coeffs(), Quat(-1, 0, 0, 0).coeffs(), 0.0);
    EXPECT_EIGEN_NEAR((i * j * k).coeffs(), Quat(-1, 0, 0, 0).coeffs(), 0.0);
    EXPECT_EIGEN_NEAR((i * j).coeffs(), k.coeffs(), 0.0);
}

TEST(Quaternion, ProjectionMatchesSeedFormula) {
    std::mt19937_64 rng(7);
    for (const Quat& q : sample_turns()) {
        const Vec3 r = random_vec(rng);
        EXPECT_EIGEN_NEAR(to_turned(q, r), seed_projection(q, r), 1e-12);
        EXPECT_EIGEN_NEAR(to_base(q, to_turned(q, r)), r, 1e-12);
        EXPECT_NEAR(to_turned(q, r).norm(), r.norm(), 1e-12);
    }
}

TEST(Quaternion, CompositionOfTurns) {
    // C is B turned by q2, B is A turned by q1 -> C is A turned by q1 ∘ q2.
    std::mt19937_64 rng(8);
    const auto turns = sample_turns();
    for (size_t n = 0; n + 1 < turns.size(); ++n) {
        const Quat& q1 = turns[n];
        const Quat& q2 = turns[n + 1];
        const Vec3 r_a = random_vec(rng);
        EXPECT_EIGEN_NEAR(to_turned(q1 * q2, r_a), to_turned(q2, to_turned(q1, r_a)), 1e-12);
        // norm is multiplicative, conjugate reverses products
        EXPECT_NEAR((q1 * q2).norm(), q1.norm() * q2.norm(), 1e-14);
        EXPECT_EIGEN_NEAR((q1 * q2).conjugate().coeffs(),
                          (q2.conjugate() * q1.conjugate()).coeffs(), 1e-15);
    }
}

TEST(Quaternion, ElementaryTurnsMoveAxesAsStated) {
    // Frame 0 is frame 3 turned by Y(-N): x0 points at azimuth N from north towards east.
    const double n = 0.3;
    const Vec3 x0_in_3 = to_base(turn_y(-n), Vec3::UnitX());
    EXPECT_EIGEN_NEAR(x0_in_3, Vec3(std::cos(n), 0.0, std::sin(n)), 1e-15);
    // Z(a) turns x toward y.
    EXPECT_EIGEN_NEAR(to_base(turn_z(0.2), Vec3::UnitX()), Vec3(std::cos(0.2), std::sin(0.2), 0),
                      1e-15);
    // X(a) turns y toward z.
    EXPECT_EIGEN_NEAR(to_base(turn_x(0.2), Vec3::UnitY()), Vec3(0, std::cos(0.2), std::sin(0.2)),
                      1e-15);
}

TEST(Quaternion, RotationVectorRoundTrip) {
    for (const Quat& q : sample_turns()) {
        const Vec3 v = rotation_vector(q);
        EXPECT_LE(v.norm(), M_PI + 1e-12);
        const Quat back = from_rotation_vector(v);
        EXPECT_NEAR(turn_angle_between(q, back), 0.0, 1e-7);
        EXPECT_NEAR(turn_angle_between(q, Quat(-q.coeffs())), 0.0, 1e-7);  // q and -q
    }
    // tiny angles keep full relative precision
    const Vec3 tiny(1e-10, -3e-10, 2e-10);
    EXPECT_EIGEN_NEAR(rotation_vector(from_rotation_vector(tiny)), tiny, 1e-24);
    EXPECT_NEAR(turn_angle_between(Quat::Identity(), turn_x(0.5)), 0.5, 1e-15);
}

TEST(Quaternion, SmallRotationSeriesMatchesTrigonometricPath) {
    // from_rotation_vector's inline series below 1e-4 rad against the sin/cos path it replaces:
    // within an ulp (the same bits in practice: glibc's cos is correctly rounded there), the
    // threshold's two sides and the zero vector included
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> u(-1.0, 1.0), decade(-20.0, -4.0);
    long same = 0, n = 0;
    const auto check = [&](const Vec3& v) {
        const Quat a = from_rotation_vector(v), b = from_rotation_vector_trig(v);
        for (int i = 0; i < 4; ++i) {
            EXPECT_LE(std::abs(a.coeffs()[i] - b.coeffs()[i]), 2.3e-16 * std::abs(b.coeffs()[i]));
        }
        same += a.coeffs() == b.coeffs() ? 1 : 0;
        ++n;
    };
    check(Vec3::Zero());
    check(Vec3(1e-4, 0.0, 0.0));
    check(Vec3(std::nextafter(1e-4, 0.0), 0.0, 0.0));
    check(Vec3(0.0, -0.99e-4, 1e-6));
    for (int i = 0; i < 200000; ++i) {
        Vec3 v(u(rng), u(rng), u(rng));
        if (v.norm() == 0.0) continue;
        check(v.normalized() * std::pow(10.0, decade(rng)));
    }
    EXPECT_GE(same, n - n / 1000);  // bit for bit nearly always
}

TEST(Quaternion, TiltFromVerticalInvertsBodyTurn) {
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> tilt(-1.5, 1.5), yaw(-M_PI, M_PI);
    for (int i = 0; i < 200; ++i) {
        const Vec3 alpha(tilt(rng), yaw(rng), tilt(rng));
        const Vec3 u = to_turned(body_turn(alpha), Vec3(0, 9.8, 0));
        const Eigen::Vector2d t = tilt_from_vertical(u);
        EXPECT_NEAR(t[0], alpha.x(), 1e-12);
        EXPECT_NEAR(t[1], alpha.z(), 1e-12);
    }
}
