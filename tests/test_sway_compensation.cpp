// The sway compensator (issue 12, estimator side) fed with the true increments of SwayMotion (no
// sensor errors, no quantization). docs/sway.md.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>

#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/sway_compensation.hpp"
#include "sinsalign/sim/random.hpp"
#include "sinsalign/sim/sway.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

constexpr double kT1 = 1e-3;
constexpr double kGyroPulse = 0.1 * kRadPerArcsec;
constexpr double kAccelPulse = 1e-3;
constexpr double kRateTarget = 0.002 * kRadpsPerDegph;  // 9.7e-9 rad/s
constexpr double kForceTarget = 2e-5;                   // m/s²

Quat test_attitude() {
    return body_turn(Vec3(deg_to_rad(0.5), deg_to_rad(40.0), deg_to_rad(45.0)));
}

/// The true per-tick increments of the swaying body (static part + sway difference).
struct TrueIncrements {
    SwayMotion m;
    Array6 prev = Array6::Zero();
    Array6 stat;
    TrueIncrements(const SwayParams& p, const Site& s, const Quat& q, std::uint64_t seed)
        : m(p, s, q, kT1, seed) {
        stat.head<3>() = m.omega_1_static().array() * kT1;
        stat.tail<3>() = m.a_1_static().array() * kT1;
    }
    Array6 next() {
        const Array6 cur = m.next();
        const Array6 inc = cur - prev + stat;
        prev = cur;
        return inc;
    }
};

SwayParams issue_case() {
    SwayParams p;  // phase-shifted 60″ at 2 Hz, 3 m lever arm
    p.amplitude_rad = Vec3::Constant(arcsec_to_rad(60.0));
    p.frequency_hz = 2.0;
    p.phase_rad = Vec3(0.0, 0.5 * kPi, 1.2 * kPi);
    p.lever_arm_m = Vec3(0.4, 3.0, -0.5);
    return p;
}

}  // namespace

namespace {

struct Residuals {
    Vec3 raw_rate, raw_force;    // uncompensated means minus the static body's
    Vec3 exp_rate, exp_force;    // the closed forms of those
    double rate_err, force_err;  // compensated, in the mean body axes
    double att_err;              // mean attitude from D's mean attitude
    double offset, offset_expected;
};

/// 600 s of sway through the compensator (τ = 10 s); means over [200, 600] s (whole periods).
Residuals run_case(const SwayParams& p, const Site& site) {
    TrueIncrements truth(p, site, test_attitude(), 1);
    SwayCompensatorParams cp;
    cp.time_constant_s = 10.0;
    cp.mean_from_s = 200.0;
    SwayCompensator comp(cp, kT1);
    const long from = 200000, to = 600000;
    Array6 raw_sum = Array6::Zero(), out_from = Array6::Zero();
    Quat q_ref = Quat::Identity();
    Vec3 d_sum = Vec3::Zero();  // D's attitude over the window: D sways a little about its mean
    for (long n = 1; n <= to; ++n) {
        const Array6 inc = truth.next();
        comp.tick(inc);
        const Quat q_0_D = truth.m.attitude() * comp.body_in_frame().conjugate();  // true D
        if (n == from) {
            out_from = comp.cumulative();
            q_ref = q_0_D;
        }
        if (n > from) {
            raw_sum += inc;
            d_sum += rotation_vector(q_ref.conjugate() * q_0_D);
        }
    }
    const double window = static_cast<double>(to - from) * kT1;
    const Vec3 om = truth.m.omega_1_static(), a = truth.m.a_1_static();
    Residuals r;
    r.raw_rate = raw_sum.head<3>().matrix() / window - om;
    r.raw_force = raw_sum.tail<3>().matrix() / window - a;
    r.exp_rate = sway_mean_rate(p, om);
    r.exp_force = lever_arm_mean_force(p, a, om);
    const Array6 out = (comp.cumulative() - out_from) / window;
    r.rate_err = (comp.to_mean_body(out.head<3>().matrix()) - om).norm();
    r.force_err = (comp.to_mean_body(out.tail<3>().matrix()) - a).norm();
    const Quat q_0_D = q_ref * from_rotation_vector(d_sum / static_cast<double>(to - from));
    r.att_err = turn_angle_between(comp.mean_body_attitude(q_0_D), test_attitude());
    r.offset = comp.mean_body_rotation().norm();
    r.offset_expected = cp.time_constant_s * om.norm();
    return r;
}

}  // namespace

TEST(SwayCompensation, OutputAveragesToTheStaticBody) {
    const Site site = make_site(EarthConstants{}, deg_to_rad(55.0), deg_to_rad(30.0));
    const Residuals r = run_case(issue_case(), site);
    // without compensation: the raw means differ by the coning and lever-arm terms
    EXPECT_LT((r.raw_rate - r.exp_rate).norm(), 0.01 * r.exp_rate.norm());
    EXPECT_LT((r.raw_force - r.exp_force).norm(), 0.01 * r.exp_force.norm());
    EXPECT_GT(r.raw_rate.norm(), 5.0 * kRateTarget);
    EXPECT_GT(r.raw_force.norm(), 0.5 * kForceTarget);
    // with it: the static body's Earth rate and gravity in the mean body axes
    EXPECT_LT(r.rate_err, 1e-3 * kRateTarget);
    EXPECT_LT(r.force_err, 1e-3 * kForceTarget);
    EXPECT_LT(r.att_err, arcsec_to_rad(0.001));
    // D is the mean body turned by ≈ −τΩ (the loop's lag), reported by mean_body_rotation
    EXPECT_NEAR(r.offset, r.offset_expected, 0.01 * r.offset_expected);
    std::printf("[sway] uncompensated: rate %.4e °/h (coning %.4e), force %.4e m/s² (lever %.4e)\n",
                radps_to_degph(r.raw_rate.norm()), radps_to_degph(r.exp_rate.norm()),
                r.raw_force.norm(), r.exp_force.norm());
    std::printf(
        "[sway] compensated residual: rate %.3e °/h (%.3e rad/s), force %.3e m/s², mean "
        "attitude %.3e″\n",
        radps_to_degph(r.rate_err), r.rate_err, r.force_err, rad_to_arcsec(r.att_err));
}

TEST(SwayCompensation, AnyPhasesAndLeverArms) {
    // 20–120″ per axis, 0.2–5 Hz (periods that divide the 400 s window), uniform phases, r ≤ 5 m
    const long periods[] = {200,  250,  320,  400,  500,  625,  640,  800, 1000,
                            1250, 1600, 2000, 2500, 3125, 3200, 4000, 5000};
    Rng rng(1212);
    const Site site = make_site(EarthConstants{}, deg_to_rad(40.0), deg_to_rad(-70.0));
    double worst_rate = 0.0, worst_force = 0.0, worst_att = 0.0;
    for (int c = 0; c < 6; ++c) {
        SwayParams p;
        for (int i = 0; i < 3; ++i) p.amplitude_rad[i] = arcsec_to_rad(rng.uniform(20.0, 120.0));
        const long m = periods[rng.bits() % std::size(periods)];
        p.frequency_hz = 1.0 / (static_cast<double>(m) * kT1);
        for (int i = 0; i < 3; ++i) p.phase_rad[i] = rng.uniform(-kPi, kPi);
        Vec3 lever;
        for (int i = 0; i < 3; ++i) lever[i] = rng.uniform(-1.0, 1.0);
        p.lever_arm_m = lever.normalized() * rng.uniform(0.0, 5.0);
        const Residuals r = run_case(p, site);
        EXPECT_LT(r.rate_err, 0.01 * kRateTarget) << "case " << c << " f " << p.frequency_hz;
        EXPECT_LT(r.force_err, 0.01 * kForceTarget) << "case " << c << " f " << p.frequency_hz;
        EXPECT_LT(r.att_err, arcsec_to_rad(0.01)) << "case " << c;
        worst_rate = std::max(worst_rate, r.rate_err);
        worst_force = std::max(worst_force, r.force_err);
        worst_att = std::max(worst_att, r.att_err);
    }
    std::printf(
        "[sway] 6 random cases, compensated worst: rate %.3e °/h, force %.3e m/s², "
        "attitude %.3e″\n",
        radps_to_degph(worst_rate), worst_force, rad_to_arcsec(worst_att));
}

TEST(SwayCompensation, FrozenFrameReproducesTheTrueMotion) {
    // τ = ∞: D is the body at t = 0 frozen in inertial space. With the Earth rate on, the
    // compensator's attitude must be the true q_Fi_1(t) = q_0_1(0)⁻¹ ∘ exp(Ω_0 t) ∘ q_0_1(t);
    // with it off, its velocity must be the sensor point's: C_D_0 (a_0 t + ṗ_0(t) − ṗ_0(0)).
    // 120″ at 5 Hz, r = 5 m; with the random sway on, its white angular acceleration makes the
    // lever-arm force change within a tick in a way no two-sample sculling can follow: the
    // velocity then drifts by ~1e-7 m/s² (0.5 % of the 2e-5 m/s² target), see docs/sway.md.
    SwayParams p = issue_case();
    p.amplitude_rad = Vec3::Constant(arcsec_to_rad(120.0));
    p.frequency_hz = 5.0;
    p.lever_arm_m = Vec3(1.0, 4.8, -1.0);
    SwayCompensatorParams cp;
    cp.time_constant_s = std::numeric_limits<double>::infinity();
    struct Case {
        bool earth, random;
        double v_bound_pulse;
    };
    for (const Case& c :
         {Case{true, false, 0.0}, Case{false, false, 1e-3}, Case{false, true, 0.2}}) {
        EarthConstants ec;
        if (!c.earth) ec.omega_radps = 0.0;
        const Site site = make_site(ec, deg_to_rad(55.0), deg_to_rad(30.0));
        SwayParams pc = p;
        if (c.random) {
            pc.random_rms_rad = Vec3::Constant(arcsec_to_rad(30.0));
            pc.random_frequency_hz = 3.0;
            pc.random_damping = 0.2;
        }
        TrueIncrements truth(pc, site, test_attitude(), 3);
        const Quat q0 = truth.m.attitude();
        const Vec3 pdot0 = truth.m.sensor_velocity_0();  // ṗ_0(0)
        SwayCompensator comp(cp, kT1);
        double worst_att = 0.0, worst_v = 0.0;
        for (long n = 1; n <= 600000; ++n) {
            comp.tick(truth.next());
            if (n % 1000 != 0) continue;
            const double t = static_cast<double>(n) * kT1;
            const Quat q_true =
                q0.conjugate() * from_rotation_vector(site.omega_0 * t) * truth.m.attitude();
            worst_att = std::max(worst_att, turn_angle_between(q_true, comp.body_in_frame()));
            if (!c.earth) {
                const Vec3 v_true =
                    to_turned(q0, Vec3(site.a_0 * t + truth.m.sensor_velocity_0() - pdot0));
                const Vec3 v = comp.cumulative().tail<3>().matrix();
                worst_v = std::max(worst_v, (v - v_true).cwiseAbs().maxCoeff());
            }
        }
        EXPECT_EQ(comp.cumulative().head<3>().matrix(), Vec3::Zero());  // D does not turn
        EXPECT_LT(worst_att / kGyroPulse, 1e-3) << "earth " << c.earth << " random " << c.random;
        if (!c.earth) {
            EXPECT_LT(worst_v / kAccelPulse, c.v_bound_pulse) << "random " << c.random;
        }
        std::printf(
            "[sway] frozen frame over 600 s (Earth rate %s, random %s): attitude %.3e "
            "pulse, velocity %.3e pulse\n",
            c.earth ? "on" : "off", c.random ? "on" : "off", worst_att / kGyroPulse,
            worst_v / kAccelPulse);
    }
}

TEST(SwayCompensation, StaticBodyPassesThrough) {
    // No sway: the output is a static body's readings in D (D = the body turned by ≈ −τΩ).
    const Site site = make_site(EarthConstants{}, deg_to_rad(55.0), deg_to_rad(30.0));
    TrueIncrements truth(SwayParams{}, site, test_attitude(), 1);
    SwayCompensatorParams cp;
    cp.mean_from_s = 200.0;
    SwayCompensator comp(cp, kT1);
    Array6 at200 = Array6::Zero();
    for (long n = 1; n <= 300000; ++n) {
        comp.tick(truth.next());
        if (n == 200000) at200 = comp.cumulative();
    }
    const Array6 mean = (comp.cumulative() - at200) / 100.0;
    EXPECT_LT((comp.to_mean_body(mean.head<3>().matrix()) - truth.m.omega_1_static()).norm(),
              1e-12);
    EXPECT_LT((comp.to_mean_body(mean.tail<3>().matrix()) - truth.m.a_1_static()).norm(), 1e-10);
    EXPECT_THROW(SwayCompensator(SwayCompensatorParams{0.0, 0.0}, kT1), std::invalid_argument);
    EXPECT_THROW(SwayCompensator(cp, 0.0), std::invalid_argument);
}
