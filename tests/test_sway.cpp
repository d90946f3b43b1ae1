// The swaying launcher, simulation side (issue 12): tests/../docs/sway.md.
//
// Pulse weights used as the yardstick: 0.1″ = 4.85e-7 rad (gyro), 1e-3 m/s (accelerometer).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/random.hpp"
#include "sinsalign/sim/sway.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

constexpr double kT1 = 1e-3;
constexpr double kGyroPulse = 0.1 * kRadPerArcsec;
constexpr double kAccelPulse = 1e-3;

Site test_site() { return make_site(EarthConstants{}, deg_to_rad(55.0), deg_to_rad(30.0)); }
Quat test_attitude() {
    return body_turn(Vec3(deg_to_rad(0.5), deg_to_rad(40.0), deg_to_rad(45.0)));
}

/// A random harmonic case: amplitudes 20–120″ per axis, a period of an integer number m of ticks
/// (f = 1/(m T1) in 0.2–5 Hz), uniform phases, a lever arm of up to 5 m.
SwayParams random_case(Rng& rng) {
    SwayParams p;
    for (int i = 0; i < 3; ++i) p.amplitude_rad[i] = arcsec_to_rad(rng.uniform(20.0, 120.0));
    const long m = std::lround(rng.uniform(200.0, 5000.0));
    p.frequency_hz = 1.0 / (static_cast<double>(m) * kT1);
    for (int i = 0; i < 3; ++i) p.phase_rad[i] = rng.uniform(-kPi, kPi);
    Vec3 r;
    for (int i = 0; i < 3; ++i) r[i] = rng.uniform(-1.0, 1.0);
    p.lever_arm_m = r.normalized() * rng.uniform(0.0, 5.0);
    return p;
}
long period_ticks(const SwayParams& p) { return std::lround(1.0 / (p.frequency_hz * kT1)); }

/// Independent reference for one tick: the attitude from quaternions, rates and accelerations by
/// finite differences (5-point stencils), composite Simpson with `panels` panels.
struct Reference {
    SwayParams p;
    Site site;
    Quat q_0_1m;
    // the random part's end states of the tick (cubic Hermite between them)
    Vec3 x0 = Vec3::Zero(), v0 = Vec3::Zero(), x1 = Vec3::Zero(), v1 = Vec3::Zero();
    double t0 = 0.0;

    Vec3 theta(double t) const {
        const double w = 2.0 * kPi * p.frequency_hz;
        Vec3 th;
        for (int i = 0; i < 3; ++i) th[i] = p.amplitude_rad[i] * std::sin(w * t + p.phase_rad[i]);
        const double s = (t - t0) / kT1;
        const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = (s * s * s - 2 * s * s + s) * kT1;
        const double h01 = -2 * s * s * s + 3 * s * s, h11 = (s * s * s - s * s) * kT1;
        return th + h00 * x0 + h10 * v0 + h01 * x1 + h11 * v1;
    }
    Quat q(double t) const { return q_0_1m * from_rotation_vector(theta(t)); }
    Vec3 p0(double t) const { return q(t) * p.lever_arm_m; }
    /// Total rates ω_1 (gyro) and f_1 (accelerometer), body axes.
    void rates(double t, Vec3& omega_1, Vec3& f_1) const {
        const double h = 1e-5;
        Eigen::Vector4d d = Eigen::Vector4d::Zero();
        const double cq[5] = {1.0, -8.0, 0.0, 8.0, -1.0};
        for (int k = 0; k < 5; ++k) {
            if (k == 2) continue;
            const Quat qk = q(t + (k - 2) * h);
            d += cq[k] * Eigen::Vector4d(qk.w(), qk.x(), qk.y(), qk.z());
        }
        d /= 12.0 * h;
        const Quat qt = q(t);
        const Quat qdot(d[0], d[1], d[2], d[3]);
        const Quat wq = qt.conjugate() * qdot;  // ½ (0, ω_1 relative to frame 0)
        const Vec3 omega_rel = 2.0 * wq.vec();
        omega_1 = to_turned(qt, site.omega_0) + omega_rel;
        const double hp = 1e-4;
        Vec3 p1 = Vec3::Zero(), p2 = Vec3::Zero();
        const double c1[5] = {1.0, -8.0, 0.0, 8.0, -1.0};
        const double c2[5] = {-1.0, 16.0, -30.0, 16.0, -1.0};
        for (int k = 0; k < 5; ++k) {
            const Vec3 pk = p0(t + (k - 2) * hp);
            p1 += c1[k] * pk;
            p2 += c2[k] * pk;
        }
        p1 /= 12.0 * hp;
        p2 /= 12.0 * hp * hp;
        const Vec3 f_0 = site.a_0 + p2 + 2.0 * site.omega_0.cross(p1);
        f_1 = to_turned(qt, f_0);
    }
    /// ∫ over [t0, t0 + T1] of the rates minus the static ones.
    Array6 tick_difference(int panels, const Vec3& omega_1n, const Vec3& a_1n) const {
        Array6 sum = Array6::Zero();
        for (int j = 0; j <= panels; ++j) {
            const double w = (j == 0 || j == panels) ? 1.0 : (j % 2 == 1 ? 4.0 : 2.0);
            Vec3 om, f;
            rates(t0 + kT1 * j / panels, om, f);
            sum.head<3>() += w * (om - omega_1n).array();
            sum.tail<3>() += w * (f - a_1n).array();
        }
        return sum * (kT1 / panels / 3.0);
    }
};

}  // namespace

TEST(Sway, ZeroParamsGiveExactZeros) {
    SwayParams p;
    p.lever_arm_m = Vec3(1.0, 5.0, -2.0);
    p.frequency_hz = 2.0;
    p.phase_rad = Vec3(0.3, 1.0, 2.0);
    EXPECT_FALSE(p.any());
    SwayMotion m(p, test_site(), test_attitude(), kT1, 1);
    for (int n = 0; n < 5000; ++n) {
        const Array6& d = m.next();
        for (int i = 0; i < 6; ++i) ASSERT_EQ(d[i], 0.0) << "tick " << n << " channel " << i;
    }
    EXPECT_EQ(m.sensor_velocity_0(), Vec3::Zero());
    p.amplitude_rad.x() = 1e-6;
    EXPECT_TRUE(p.any());
    SwayParams q;
    q.random_rms_rad.z() = 1e-6;
    EXPECT_TRUE(q.any());
}

TEST(Sway, RejectsBadParameters) {
    SwayParams p;
    p.random_rms_rad = Vec3(1e-4, 0, 0);
    EXPECT_THROW(SwayMotion(p, test_site(), test_attitude(), kT1, 1), std::invalid_argument);
    p.random_frequency_hz = 1.0;
    EXPECT_THROW(SwayMotion(p, test_site(), test_attitude(), kT1, 1), std::invalid_argument);
    p.random_damping = 0.2;
    EXPECT_NO_THROW(SwayMotion(p, test_site(), test_attitude(), kT1, 1));
    EXPECT_THROW(SwayMotion(p, test_site(), test_attitude(), 0.0, 1), std::invalid_argument);
    SwayParams h;
    h.frequency_hz = -1.0;
    EXPECT_THROW(SwayMotion(h, test_site(), test_attitude(), kT1, 1), std::invalid_argument);
}

TEST(Sway, ClosedFormsMatchTheIssueNumbers) {
    SwayParams c;  // 60″, 2 Hz, 90° between x and y
    c.amplitude_rad = Vec3(arcsec_to_rad(60.0), arcsec_to_rad(60.0), 0.0);
    c.frequency_hz = 2.0;
    c.phase_rad = Vec3(0.5 * kPi, 0.0, 0.0);
    const Vec3 cr = coning_mean_rate(c);
    // ½ a² ω = 0.1097 °/h, about z; x leads y by 90°: −½ a² ω sin(φ_x − φ_y) < 0
    EXPECT_NEAR(radps_to_degph(cr.z()), -0.10966, 1e-4);
    EXPECT_EQ(cr.x(), 0.0);
    EXPECT_EQ(cr.y(), 0.0);
    SwayParams l;  // 120″ about x at 5 Hz, r = 5 m along y
    l.amplitude_rad = Vec3(arcsec_to_rad(120.0), 0.0, 0.0);
    l.frequency_hz = 5.0;
    l.lever_arm_m = Vec3(0.0, 5.0, 0.0);
    const Vec3 lf = lever_arm_mean_force(l, Vec3::Zero());
    // centripetal, towards the pivot: −½ a² ω² r = −8.35e-4 m/s² along y
    EXPECT_NEAR(lf.y(), -8.354e-4, 1e-6);
    EXPECT_NEAR(lf.x(), 0.0, 1e-18);
    EXPECT_NEAR(lf.z(), 0.0, 1e-18);
    // gravity tilting: sway about x of a body with f along y reads g cos θ ≈ g (1 − θ²/2)
    const Vec3 g(0.0, 9.8, 0.0);
    SwayParams t = l;
    t.lever_arm_m.setZero();
    EXPECT_NEAR(lever_arm_mean_force(t, g).y(),
                -0.25 * l.amplitude_rad.x() * l.amplitude_rad.x() * 9.8, 1e-18);
}

TEST(Sway, GyroOscillationHasTheSwayRateAmplitude) {
    Rng rng(1201);
    const Site site = test_site();
    double worst = 0.0, worst_phase = 0.0;
    for (int c = 0; c < 20; ++c) {
        const SwayParams p = random_case(rng);
        SwayMotion m(p, site, test_attitude(), kT1, 7);
        const long per = period_ticks(p);
        const long periods = std::max<long>(5, (10000 + per - 1) / per);
        const long n_ticks = per * periods;
        const double w = 2.0 * kPi * p.frequency_hz;
        Eigen::Array3d sc = Eigen::Array3d::Zero(), ss = Eigen::Array3d::Zero();
        Array6 prev = Array6::Zero();
        for (long n = 1; n <= n_ticks; ++n) {
            const Array6 cur = m.next();
            const double tm = (static_cast<double>(n) - 0.5) * kT1;
            const Eigen::Array3d rate = (cur - prev).head<3>() / kT1;  // minus the static rate
            sc += rate * std::cos(w * tm);
            ss += rate * std::sin(w * tm);
            prev = cur;
        }
        sc *= 2.0 / static_cast<double>(n_ticks);
        ss *= 2.0 / static_cast<double>(n_ticks);
        for (int i = 0; i < 3; ++i) {
            // θ̇_i = a_i ω cos(ωt + φ_i) = a_i ω (cos φ_i cos ωt − sin φ_i sin ωt)
            const double amp = std::hypot(sc[i], ss[i]);
            const double expect = w * p.amplitude_rad[i];
            const double rel = std::abs(amp / expect - 1.0);
            const double phase = std::atan2(-ss[i], sc[i]);
            const double dphase = std::abs(wrap_pi(phase - p.phase_rad[i]));
            worst = std::max(worst, rel);
            worst_phase = std::max(worst_phase, dphase);
            EXPECT_LT(rel, 0.02) << "case " << c << " axis " << i << " f " << p.frequency_hz;
            EXPECT_LT(dphase, 0.02) << "case " << c << " axis " << i;
        }
    }
    std::printf("[sway] gyro amplitude: worst relative error %.3e, worst phase error %.3e rad\n",
                worst, worst_phase);
}

TEST(Sway, MeanRateAndForceAreTheClosedForms) {
    Rng rng(1202);
    const Site site = test_site();
    double worst_g = 0.0, worst_a = 0.0;
    for (int c = 0; c < 20; ++c) {
        const SwayParams p = random_case(rng);
        SwayMotion m(p, site, test_attitude(), kT1, 7);
        const long per = period_ticks(p);
        const long n_ticks = per * std::max<long>(1, std::lround(100000.0 / per));
        for (long n = 0; n < n_ticks; ++n) m.next();
        const double t = static_cast<double>(n_ticks) * kT1;
        const Vec3 mean_g = m.cumulative_difference().head<3>().matrix() / t;
        const Vec3 mean_a = m.cumulative_difference().tail<3>().matrix() / t;
        const Vec3 exp_g = sway_mean_rate(p, m.omega_1_static());
        const Vec3 exp_a = lever_arm_mean_force(p, m.a_1_static(), m.omega_1_static());
        // the coning is the whole gyro term but for ½(M − tr M)Ω, < 1e-10 rad/s here
        EXPECT_LT((exp_g - coning_mean_rate(p)).norm(), 1e-10);
        for (int i = 0; i < 3; ++i) {
            // 5 % signed, with a floor for components the phases make vanish (fourth-order terms
            // a⁴ω < 4e-12 rad/s, a⁴ω²r < 1e-9 m/s²)
            EXPECT_LE(std::abs(mean_g[i] - exp_g[i]), 0.05 * std::abs(exp_g[i]) + 2e-11)
                << "case " << c << " axis " << i << " expected " << exp_g[i];
            EXPECT_LE(std::abs(mean_a[i] - exp_a[i]), 0.05 * std::abs(exp_a[i]) + 1e-9)
                << "case " << c << " axis " << i << " expected " << exp_a[i];
            if (std::abs(exp_g[i]) > 1e-9)
                worst_g = std::max(worst_g, std::abs(mean_g[i] / exp_g[i] - 1.0));
            if (std::abs(exp_a[i]) > 1e-6)
                worst_a = std::max(worst_a, std::abs(mean_a[i] / exp_a[i] - 1.0));
        }
    }
    std::printf("[sway] mean vs closed form: worst relative error coning %.3e, lever arm %.3e\n",
                worst_g, worst_a);
}

TEST(Sway, SensorVelocityAndPositionStayBounded) {
    SwayParams p;
    p.amplitude_rad = Vec3::Constant(arcsec_to_rad(120.0));
    p.frequency_hz = 2.0;
    p.phase_rad = Vec3(0.0, 2.0, 4.0);
    p.lever_arm_m = Vec3(1.0, 4.8, 0.5);
    SwayMotion m(p, test_site(), test_attitude(), kT1, 3);
    const double w = 2.0 * kPi * p.frequency_hz;
    const double vbound = p.amplitude_rad.norm() * w * p.lever_arm_m.norm();
    const double pbound = p.amplitude_rad.norm() * p.lever_arm_m.norm();
    double vmax_first = 0.0, vmax_last = 0.0, pmax = 0.0;
    Vec3 vsum_last = Vec3::Zero(), psum_last = Vec3::Zero();
    const long n_ticks = 600000, per = 500;
    for (long n = 1; n <= n_ticks; ++n) {
        m.next();
        const Vec3 v = m.sensor_velocity_0();
        const Vec3 x = m.sensor_offset_0();
        if (n <= 10 * per) vmax_first = std::max(vmax_first, v.norm());
        if (n > n_ticks - 10 * per) {
            vmax_last = std::max(vmax_last, v.norm());
            vsum_last += v;
            psum_last += x;
        }
        pmax = std::max(pmax, x.norm());
    }
    EXPECT_LE(vmax_first, vbound * 1.001);
    EXPECT_GT(vmax_first, 0.3 * vbound);
    EXPECT_NEAR(vmax_last, vmax_first, 1e-9 * vmax_first);  // no growth over 600 s
    EXPECT_LE(pmax, pbound * 1.001);
    // mean velocity over whole periods vanishes; the mean offset is second order (a² r)
    EXPECT_LT((vsum_last / (10.0 * per)).norm(), 1e-12);
    EXPECT_LT((psum_last / (10.0 * per)).norm(),
              p.amplitude_rad.squaredNorm() * p.lever_arm_m.norm());
    std::printf("[sway] sensor velocity amplitude %.4e m/s (bound r·|a|·ω = %.4e)\n", vmax_first,
                vbound);
}

/// The largest per-tick error, in pulses (gyro, accelerometer), of the motion's increments
/// against the 64-panel reference over 200 ticks at the start, the middle and the end of 600 s.
std::pair<double, double> worst_tick_error(const SwayParams& p, std::uint64_t seed) {
    const Site site = test_site();
    const Quat q0 = test_attitude();
    SwayMotion m(p, site, q0, kT1, seed);
    Reference ref{p, site, q0};
    double worst_g = 0.0, worst_a = 0.0;
    const long windows[3] = {0, 300000, 599800};
    long n = 0;
    Array6 prev = Array6::Zero();
    for (long start : windows) {
        while (n < start) {
            prev = m.next();
            ++n;
        }
        for (int k = 0; k < 200; ++k) {
            ref.t0 = static_cast<double>(n) * kT1;
            ref.x0 = m.random_theta();
            ref.v0 = m.random_theta_rate();
            const Array6 cur = m.next();
            ++n;
            ref.x1 = m.random_theta();
            ref.v1 = m.random_theta_rate();
            const Array6 got = cur - prev;
            prev = cur;
            const Array6 want = ref.tick_difference(64, m.omega_1_static(), m.a_1_static());
            worst_g = std::max(worst_g, (got - want).head<3>().abs().maxCoeff() / kGyroPulse);
            worst_a = std::max(worst_a, (got - want).tail<3>().abs().maxCoeff() / kAccelPulse);
        }
    }
    return {worst_g, worst_a};
}

TEST(Sway, IntegrationErrorIsFarBelowAPulse) {
    SwayParams p;
    p.amplitude_rad = Vec3(arcsec_to_rad(120.0), arcsec_to_rad(100.0), arcsec_to_rad(110.0));
    p.frequency_hz = 5.0;
    p.phase_rad = Vec3(0.3, 1.9, -2.2);
    p.lever_arm_m = Vec3(1.0, 4.8, -1.0);
    p.random_rms_rad = Vec3::Constant(arcsec_to_rad(30.0));
    p.random_frequency_hz = 3.0;
    p.random_damping = 0.2;
    const auto [worst_g, worst_a] = worst_tick_error(p, 11);
    EXPECT_LT(worst_g, 1e-4);
    EXPECT_LT(worst_a, 1e-4);
    std::printf(
        "[sway] per-tick integration error vs 64-panel reference: gyro %.3e, accel %.3e "
        "pulse\n",
        worst_g, worst_a);
}

TEST(Sway, TheCostTargetsSwayKeepsItsMeasuredAccuracy) {
    // issue 23 (d): 60″ at 2 Hz, phases (0, 90°, 216°), r = (0.5, 3, 0.5) m, wind 30″ RMS at
    // 0.3 Hz, ζ = 0.05. Its grid (M, m) is coarser than the fast case's; the error must stay at
    // the 1.4e-7 pulse the per-tick quadrature had (docs/sway.md).
    SwayParams p;
    p.amplitude_rad = Vec3::Constant(arcsec_to_rad(60.0));
    p.frequency_hz = 2.0;
    p.phase_rad = Vec3(0.0, deg_to_rad(90.0), deg_to_rad(216.0));
    p.lever_arm_m = Vec3(0.5, 3.0, 0.5);
    p.random_rms_rad = Vec3::Constant(arcsec_to_rad(30.0));
    p.random_frequency_hz = 0.3;
    p.random_damping = 0.05;
    for (std::uint64_t seed : {3u, 4u}) {
        const auto [worst_g, worst_a] = worst_tick_error(p, seed);
        EXPECT_LT(worst_g, 1.4e-7) << "seed " << seed;
        EXPECT_LT(worst_a, 1.4e-7) << "seed " << seed;
        std::printf("[sway] target (d), seed %d: per-tick error gyro %.3e, accel %.3e pulse\n",
                    static_cast<int>(seed), worst_g, worst_a);
    }
}

TEST(Sway, NoDriftOverSixHundredSeconds) {
    // Harmonic sway over whole periods: the cumulative minus the mean slope is periodic, so its
    // value at every period's end is the same; accumulation would make it wander.
    SwayParams p;
    p.amplitude_rad = Vec3(arcsec_to_rad(120.0), arcsec_to_rad(90.0), arcsec_to_rad(60.0));
    p.frequency_hz = 2.5;  // 400 ticks
    p.phase_rad = Vec3(0.1, 1.7, 3.0);
    p.lever_arm_m = Vec3(0.5, 5.0, 0.3);
    SwayMotion m(p, test_site(), test_attitude(), kT1, 5);
    const long per = 400, n_ticks = 600000;
    std::vector<Array6> ends;
    for (long n = 1; n <= n_ticks; ++n) {
        m.next();
        if (n % per == 0) ends.push_back(m.cumulative_difference());
    }
    const Array6 slope = ends.back() / (static_cast<double>(n_ticks) * kT1);
    double worst_g = 0.0, worst_a = 0.0;
    for (std::size_t k = 0; k < ends.size(); ++k) {
        const double t = static_cast<double>((k + 1) * per) * kT1;
        const Array6 resid = ends[k] - slope * t;
        worst_g = std::max(worst_g, resid.head<3>().abs().maxCoeff() / kGyroPulse);
        worst_a = std::max(worst_a, resid.tail<3>().abs().maxCoeff() / kAccelPulse);
    }
    EXPECT_LT(worst_g, 1e-5);
    EXPECT_LT(worst_a, 1e-5);
    std::printf(
        "[sway] 600 s: cumulative minus mean slope at period ends: gyro %.3e, accel %.3e "
        "pulse\n",
        worst_g, worst_a);
}

TEST(Sway, DiscretizationIsExact) {
    const double wn = 2.0 * kPi * 1.5, zeta = 0.2, h = 1e-3;
    const SecondOrderDiscrete d = discretize_second_order(wn, zeta, h);
    // closed-form transition of the underdamped system
    const double wd = wn * std::sqrt(1.0 - zeta * zeta), e = std::exp(-zeta * wn * h);
    const double c = std::cos(wd * h), s = std::sin(wd * h);
    Eigen::Matrix2d phi;
    phi << e * (c + zeta * wn / wd * s), e * s / wd, -e * wn * wn / wd * s,
        e * (c - zeta * wn / wd * s);
    EXPECT_LT((d.phi - phi).cwiseAbs().maxCoeff(), 1e-15);
    // the stationary covariance diag(1, ω_n²) is invariant: P = Φ P Φᵀ + Q, each entry to 1e-12
    // of itself (q00 ~ 3e-8: no cancellation)
    Eigen::Matrix2d pinf = Eigen::Vector2d(1.0, wn * wn).asDiagonal();
    const Eigen::Matrix2d back = d.phi * pinf * d.phi.transpose() + d.q;
    EXPECT_LT(std::abs(back(0, 0) - 1.0), 1e-14);
    EXPECT_LT(std::abs(back(1, 1) / (wn * wn) - 1.0), 1e-14);
    EXPECT_LT(std::abs(back(0, 1)), 1e-13 * wn);
    // leading terms: q00 = q h³/3, q01 = q h²/2, q11 = q h, q = 4ζω_n³
    const double q = 4.0 * zeta * wn * wn * wn;
    EXPECT_NEAR(d.q(0, 0) / (q * h * h * h / 3.0), 1.0, 0.05);
    EXPECT_NEAR(d.q(0, 1) / (q * h * h / 2.0), 1.0, 0.05);
    EXPECT_NEAR(d.q(1, 1) / (q * h), 1.0, 0.05);
    // many halvings: the same as one step of 2^k × h computed directly
    const SecondOrderDiscrete d8 = discretize_second_order(wn, zeta, 8.0 * h);
    Eigen::Matrix2d p8 = Eigen::Matrix2d::Identity(), q8 = Eigen::Matrix2d::Zero();
    for (int k = 0; k < 8; ++k) {
        q8 = d.phi * q8 * d.phi.transpose() + d.q;
        p8 = d.phi * p8;
    }
    EXPECT_LT((d8.phi - p8).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((d8.q - q8).cwiseAbs().maxCoeff() / q8.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Sway, RandomSwayHasTheRequestedRmsAndSpectrum) {
    SwayParams p;
    p.random_rms_rad = Vec3(arcsec_to_rad(20.0), arcsec_to_rad(30.0), arcsec_to_rad(40.0));
    p.random_frequency_hz = 1.5;
    p.random_damping = 0.2;
    SwayMotion m(p, test_site(), test_attitude(), kT1, 42);
    const long n_ticks = 600000;
    Eigen::Array3d s2 = Eigen::Array3d::Zero();
    // Welch: 30 segments of 20 s, periodogram of θ_x at a few frequencies (Goertzel-like sums)
    const std::vector<double> freqs = {0.3, 0.5,  0.8,  1.0, 1.2, 1.35, 1.45,
                                       1.5, 1.55, 1.65, 1.8, 2.2, 3.0,  4.5};
    std::vector<double> power(freqs.size(), 0.0);
    std::vector<double> re(freqs.size()), im(freqs.size());
    const long seg = 20000;
    for (long n = 1; n <= n_ticks; ++n) {
        m.next();
        const Eigen::Array3d th = m.theta().array();
        s2 += th * th;
        const long j = (n - 1) % seg;
        if (j == 0) std::fill(re.begin(), re.end(), 0.0), std::fill(im.begin(), im.end(), 0.0);
        const double t = static_cast<double>(j) * kT1;
        const double hann = 0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(j) / seg);
        for (std::size_t k = 0; k < freqs.size(); ++k) {
            re[k] += hann * th[0] * std::cos(2.0 * kPi * freqs[k] * t);
            im[k] += hann * th[0] * std::sin(2.0 * kPi * freqs[k] * t);
        }
        if (j == seg - 1)
            for (std::size_t k = 0; k < freqs.size(); ++k)
                power[k] += re[k] * re[k] + im[k] * im[k];
    }
    const Eigen::Array3d rms = (s2 / static_cast<double>(n_ticks)).sqrt();
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(rms[i] / p.random_rms_rad[i], 1.0, 0.10) << "axis " << i;
        std::printf("[sway] random RMS axis %d: %.4f of requested\n", i,
                    rms[i] / p.random_rms_rad[i]);
    }
    std::size_t kmax = 0;
    for (std::size_t k = 0; k < freqs.size(); ++k)
        if (power[k] > power[kmax]) kmax = k;
    // the displacement PSD peaks at f_n √(1 − 2ζ²) = 1.44 Hz
    EXPECT_NEAR(freqs[kmax], 1.45, 0.16);
    EXPECT_GT(power[kmax], 3.0 * power[0]);        // 0.3 Hz
    EXPECT_GT(power[kmax], 100.0 * power.back());  // 4.5 Hz
    std::printf("[sway] random spectrum peak at %.2f Hz (f_n = 1.5 Hz)\n", freqs[kmax]);
}

TEST(Sway, RandomSwayIsDeterministicAndCopyable) {
    SwayParams p;
    p.amplitude_rad = Vec3::Constant(arcsec_to_rad(50.0));
    p.frequency_hz = 1.0;
    p.lever_arm_m = Vec3(0, 3, 0);
    p.random_rms_rad = Vec3::Constant(arcsec_to_rad(20.0));
    p.random_frequency_hz = 2.0;
    p.random_damping = 0.3;
    SwayMotion a(p, test_site(), test_attitude(), kT1, 99);
    SwayMotion b(p, test_site(), test_attitude(), kT1, 99);
    SwayMotion c(p, test_site(), test_attitude(), kT1, 100);
    for (int n = 0; n < 3000; ++n) {
        a.next();
        b.next();
        c.next();
    }
    EXPECT_EQ(std::memcmp(a.cumulative_difference().data(), b.cumulative_difference().data(),
                          6 * sizeof(double)),
              0);
    EXPECT_NE(a.cumulative_difference()[0], c.cumulative_difference()[0]);
    SwayMotion d = a;  // a copy continues the same stream
    SwayMotion e(std::move(b));
    for (int n = 0; n < 1000; ++n) {
        a.next();
        d.next();
        e.next();
    }
    EXPECT_EQ(std::memcmp(a.cumulative_difference().data(), d.cumulative_difference().data(),
                          6 * sizeof(double)),
              0);
    EXPECT_EQ(std::memcmp(a.cumulative_difference().data(), e.cumulative_difference().data(),
                          6 * sizeof(double)),
              0);
}
