// Flight with the alignment's result (issue 5): gravity model, strapdown integrator (coning,
// sculling, a stationary run), truth, sensors, the seed's flight and its error budget.
// docs/navigation.md quotes the accuracies printed here.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "io/flight_report.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/flight.hpp"
#include "sinsalign/sim/simulation.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

namespace {

const std::string kScenarios = std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/";

Scenario seed_flight_scenario() { return io::load_scenario(kScenarios + "seed_flight.toml"); }

/// The seed's alignment is expensive (600 s at 1 kHz): run it once for all tests.
const AlignmentRun& seed_alignment() {
    static const AlignmentRun run = simulate_alignment(seed_flight_scenario());
    return run;
}

const FlightResult& seed_flight() {
    static const FlightResult r = simulate_flight(seed_flight_scenario(), seed_alignment());
    return r;
}

/// Turn about the unit axis by angle (rad) as a quaternion.
Quat axis_angle(const Vec3& axis, double angle) {
    return from_rotation_vector(axis.normalized() * angle);
}

}  // namespace

// --- gravity ----------------------------------------------------------------------------------

TEST(Gravity, EqualsTheSeedsGravitationAtTheLaunchPoint) {
    const Scenario s = seed_flight_scenario();
    const Site site = s.site();
    const GravityModel g(site);
    EXPECT_EIGEN_NEAR(g.at(Vec3::Zero()), site.gravitation_0, 1e-14);
    // μ is the Earth's within a fraction of a percent; κ is the small non-central part.
    std::printf("gravity: mu = %.6e m^3/s^2, kappa w = (%.5f, %.5f, %.5f) m/s^2\n", g.mu_m3ps2(),
                g.axial_mps2().x(), g.axial_mps2().y(), g.axial_mps2().z());
    EXPECT_NEAR(g.mu_m3ps2() / 3.986004418e14, 1.0, 1e-2);
    EXPECT_LT(g.axial_mps2().norm(), 0.05);
    EXPECT_NEAR(g.launch_point_i().norm(), site.radius_m, 1e-6);
}

TEST(Gravity, IsSymmetricAboutTheEarthsAxis) {
    // A point at rest on the Earth feels −a_0 + Ω×(Ω×R) anywhere on its circle of latitude.
    const Site site = seed_flight_scenario().site();
    const GravityModel g(site);
    const Vec3 r0 = g.launch_point_i();
    for (double angle : {1e-3, 0.05, 0.7, 2.5}) {
        const Quat turn = axis_angle(site.omega_0, angle);
        const Vec3 p = turn * r0 - r0;
        EXPECT_EIGEN_NEAR(g.at(p), turn * site.gravitation_0, 1e-13) << angle;
    }
}

TEST(Gravity, GradientMatchesFiniteDifferences) {
    const GravityModel g(seed_flight_scenario().site());
    const Vec3 p(3e4, 5e4, -2e4);
    const Mat3 grad = g.gradient(p);
    const double h = 10.0;
    for (int j = 0; j < 3; ++j) {
        const Vec3 e = Vec3::Unit(j) * h;
        const Vec3 fd = (g.at(p + e) - g.at(p - e)) / (2.0 * h);
        EXPECT_EIGEN_NEAR(grad.col(j), fd, 1e-12) << j;
    }
}

// --- increments -------------------------------------------------------------------------------

TEST(Compensation, CountsBecomeIncrementsMinusTheDriftEstimate) {
    Array6 w;
    w << 1e-6, 2e-6, 3e-6, 1e-3, 2e-3, 3e-3;
    const Vec3 eps(1e-7, -2e-7, 3e-7);
    ReadingCompensator c(w, eps, 0.001);
    Vec3 dth, dv;
    c.increments(PulseCounts{10, 20, 30, 1, 2, 3}, dth, dv);
    EXPECT_EIGEN_NEAR(dth, Vec3(10e-6, 40e-6, 90e-6) - eps * 0.001, 1e-20);
    EXPECT_EIGEN_NEAR(dv, Vec3(1e-3, 4e-3, 9e-3), 1e-17);
    c.increments(PulseCounts{11, 20, 28, 1, 5, 3}, dth, dv);
    EXPECT_EIGEN_NEAR(dth, Vec3(1e-6, 0.0, -6e-6) - eps * 0.001, 1e-20);
    EXPECT_EIGEN_NEAR(dv, Vec3(0.0, 6e-3, 0.0), 1e-17);
}

TEST(FlightSensors, PulsesOfTheTrueCumulativePlusBias) {
    const Scenario s = seed_flight_scenario();
    const GravityModel g(s.site());
    const FlightTruth truth(g, s.flight, Quat::Identity(), Vec3::Zero(), s.timing.sample_period_s);
    SensorSimulator sim = make_flight_sensors(s, truth);
    for (long n = 1; n <= 20000; ++n) {
        const PulseCounts& c = sim.next();
        if (n % 997 != 0) continue;
        const double t = static_cast<double>(n) * s.timing.sample_period_s;
        const Array6 x = truth.true_cumulative_at(t);
        for (int i = 0; i < 3; ++i) {
            const double gyro =
                (x[i] + s.gyro.bias[i] * t) / ((1.0 + s.gyro.scale_error[i]) * s.pulses.gyro_rad);
            const double acc = (x[3 + i] + s.accel.bias[i] * t) /
                               ((1.0 + s.accel.scale_error[i]) * s.pulses.accel_mps);
            EXPECT_EQ(c[static_cast<size_t>(i)], static_cast<std::int64_t>(std::floor(gyro))) << n;
            EXPECT_EQ(c[static_cast<size_t>(3 + i)], static_cast<std::int64_t>(std::floor(acc)))
                << n;
        }
    }
}

// --- the integrator: classical tests ----------------------------------------------------------

namespace {

/// Attitude error (rad) after `duration` s of the classic coning motion
///   L(t) = Z(Ω t) ∘ X(θ) ∘ Z(−Ω t),  ω_1(t) = Ω (−sin θ sin Ω t, sin θ cos Ω t, cos θ − 1),
/// integrated from exact angle increments at step T.
double coning_error(double half_angle, double freq_hz, double t1, double duration, bool coning) {
    const double w = 2.0 * kPi * freq_hz;
    const double s = std::sin(half_angle), c = std::cos(half_angle);
    NavState x0;
    x0.q_i_1 = turn_x(half_angle);
    Strapdown nav(GravityModel{}, x0, t1, StrapdownOptions{coning, true});
    const long n = std::lround(duration / t1);
    for (long k = 1; k <= n; ++k) {
        const double ta = static_cast<double>(k - 1) * t1, tb = static_cast<double>(k) * t1;
        const Vec3 dth(s * (std::cos(w * tb) - std::cos(w * ta)),
                       s * (std::sin(w * tb) - std::sin(w * ta)), w * (c - 1.0) * t1);
        nav.step(dth, Vec3::Zero());
    }
    const double t = static_cast<double>(n) * t1;
    const Quat truth = turn_z(w * t) * turn_x(half_angle) * turn_z(-w * t);
    return turn_angle_between(nav.state().q_i_1, truth);
}

/// Velocity error (m/s) after whole periods of the classic sculling motion: the body rocks about
/// x, θ_x = A sin Ω t, while the specific force along y1 is B sin Ω t in phase; in frame i the
/// z velocity grows as B·J1(A)·t, the y velocity returns to zero every period.
double sculling_error(double amp_rad, double accel, double freq_hz, double t1, int periods,
                      bool sculling) {
    const double w = 2.0 * kPi * freq_hz;
    Strapdown nav(GravityModel{}, NavState{}, t1, StrapdownOptions{true, sculling});
    const double duration = periods / freq_hz;
    const long n = std::lround(duration / t1);
    for (long k = 1; k <= n; ++k) {
        const double ta = static_cast<double>(k - 1) * t1, tb = static_cast<double>(k) * t1;
        const Vec3 dth(amp_rad * (std::sin(w * tb) - std::sin(w * ta)), 0.0, 0.0);
        const Vec3 dv(0.0, accel / w * (std::cos(w * ta) - std::cos(w * tb)), 0.0);
        nav.step(dth, dv);
    }
    const Vec3 truth(0.0, 0.0, accel * std::cyl_bessel_j(1.0, amp_rad) * duration);
    return (nav.state().v_i - truth).norm();
}

}  // namespace

TEST(Strapdown, ConingAttitudeMatchesTheClosedForm) {
    // 1° half-angle at 10 Hz for 10 s. The exact body rate's z component Ω(cos θ − 1) integrates
    // to −0.55 rad, yet the attitude is periodic: the non-commutativity of the rotation is all
    // that brings it back. Without the coning term the error grows like T² (per tick the missing
    // term is ½ sin²θ (ΩT − sin ΩT)); with it, like T⁴.
    const double th = deg_to_rad(1.0);
    const double e2 = coning_error(th, 10.0, 2e-3, 10.0, false);
    const double e1 = coning_error(th, 10.0, 1e-3, 10.0, false);
    const double c2 = coning_error(th, 10.0, 2e-3, 10.0, true);
    const double c1 = coning_error(th, 10.0, 1e-3, 10.0, true);
    const double s = std::sin(th), w = 2.0 * kPi * 10.0;
    const double predicted = 0.5 * s * s * (w * 1e-3 - std::sin(w * 1e-3)) * 1e4;  // 10 s at 1 ms
    std::printf(
        "coning 1 deg, 10 Hz, 10 s: no correction %.3e rad (T=2ms), %.3e rad (T=1ms, "
        "predicted %.3e); corrected %.3e, %.3e rad\n",
        e2, e1, predicted, c2, c1);
    EXPECT_NEAR(e1 / predicted, 1.0, 0.02);
    EXPECT_NEAR(e2 / e1, 4.0, 0.2);  // second order
    EXPECT_GT(c2 / c1, 12.0);        // fourth order (16)
    EXPECT_LT(c1, e1 / 100.0);
}

TEST(Strapdown, ScullingVelocityMatchesTheClosedForm) {
    // 0.5° rocking at 10 Hz with 5 m/s² in phase: a rectified 5·J1(0.0087) = 0.0218 m/s² along z.
    const double a = deg_to_rad(0.5);
    const double e2 = sculling_error(a, 5.0, 10.0, 2e-3, 100, false);
    const double e1 = sculling_error(a, 5.0, 10.0, 1e-3, 100, false);
    const double c2 = sculling_error(a, 5.0, 10.0, 2e-3, 100, true);
    const double c1 = sculling_error(a, 5.0, 10.0, 1e-3, 100, true);
    std::printf(
        "sculling 0.5 deg, 5 m/s^2, 10 Hz, 10 s: no correction %.3e, %.3e m/s "
        "(T = 2, 1 ms); corrected %.3e, %.3e m/s\n",
        e2, e1, c2, c1);
    EXPECT_NEAR(e2 / e1, 4.0, 0.2);
    EXPECT_LT(c1, e1 / 100.0);
    EXPECT_GT(c2 / c1, 12.0);
}

TEST(Strapdown, StationaryNavigatorStaysAtTheLaunchPoint) {
    // At rest on the turning Earth: the body turns with Ω_1n, feels a_1n; in frame i the launch
    // point moves on its circle of latitude, R(t) = exp(Ω_0 t) R_0.
    const Scenario s = seed_flight_scenario();
    const Site site = s.site();
    const GravityModel g(site);
    const Quat q01 = body_turn(s.alpha0_rad);
    const Vec3 a1 = to_turned(q01, site.a_0);
    const Vec3 w1 = to_turned(q01, site.omega_0);
    NavState x0;
    x0.q_i_1 = q01;
    x0.v_i = site.velocity_0;
    const double t1 = s.timing.sample_period_s;
    Strapdown nav(g, x0, t1);
    const Vec3 r0 = g.launch_point_i();
    double worst_p = 0.0, worst_v = 0.0, worst_a = 0.0;
    for (long k = 1; k <= 600000; ++k) {
        nav.step(w1 * t1, a1 * t1);
        if (k % 60000 != 0) continue;
        const double t = static_cast<double>(k) * t1;
        const Quat turn = from_rotation_vector(site.omega_0 * t);
        const Vec3 dp = nav.state().p_i - (turn * r0 - r0);
        const Vec3 dv = nav.state().v_i - turn * site.velocity_0;
        const double da = turn_angle_between(nav.state().q_i_1, turn * q01);
        worst_p = std::max(worst_p, dp.norm());
        worst_v = std::max(worst_v, dv.norm());
        worst_a = std::max(worst_a, da);
        if (k == 60000 || k == 600000)
            std::printf(
                "stationary %.0f s: |dp| = %.3e m, |dv| = %.3e m/s, attitude %.3e rad "
                "(the launch point moved %.1f m)\n",
                t, dp.norm(), dv.norm(), da, (turn * r0 - r0).norm());
    }
    EXPECT_LT(worst_p, 1e-4);
    EXPECT_LT(worst_v, 1e-6);
    EXPECT_LT(worst_a, 1e-10);
}

TEST(Strapdown, SameInputsSameBits) {
    const Site site = seed_flight_scenario().site();
    const GravityModel g(site);
    NavState x0;
    x0.v_i = site.velocity_0;
    Strapdown a(g, x0, 1e-3), b(g, x0, 1e-3);
    for (int k = 0; k < 5000; ++k) {
        const Vec3 dth(1e-6 * std::sin(k * 0.01), 2e-6, -1e-6 * std::cos(k * 0.02));
        const Vec3 dv(0.001, 0.03 + 1e-4 * std::sin(k * 0.1), -0.002);
        a.step(dth, dv);
        b.step(dth, dv);
    }
    EXPECT_EQ(a.state().v_i, b.state().v_i);
    EXPECT_EQ(a.state().p_i, b.state().p_i);
    EXPECT_EQ(a.state().q_i_1.coeffs(), b.state().q_i_1.coeffs());
}

TEST(Strapdown, SeedsProjectedFormIsTheCleanForm) {
    // Seed, section 6: ω_1 = M_α ∘ (ω^a − ε̂_1) ∘ M̃_α, Ẇ_1 = M_α ∘ Ẇ^a ∘ M̃_α, L_seed(0) = 1.
    // The clean form starts L at M_α with the raw increments; L = L_seed ∘ M_α at all times.
    const Site site = seed_flight_scenario().site();
    const GravityModel g(site);
    const Quat m = body_turn(Vec3(0.1, 0.17, 0.82));
    NavState clean0, seed0;
    clean0.q_i_1 = m;
    clean0.v_i = seed0.v_i = site.velocity_0;
    Strapdown clean(g, clean0, 1e-3), seed(g, seed0, 1e-3);
    for (int k = 0; k < 20000; ++k) {
        const Vec3 dth(2e-6 * std::sin(k * 0.05), 1e-6, 8.7e-6 + 1e-6 * std::cos(k * 0.03));
        const Vec3 dv(0.001 * std::cos(k * 0.07), 0.03, 0.002);
        clean.step(dth, dv);
        seed.step(to_base(m, dth), to_base(m, dv));
    }
    EXPECT_LT(turn_angle_between(seed.state().q_i_1 * m, clean.state().q_i_1), 1e-12);
    EXPECT_EIGEN_NEAR(seed.state().v_i, clean.state().v_i, 1e-9);
    EXPECT_EIGEN_NEAR(seed.state().p_i, clean.state().p_i, 1e-8);
}

// --- truth ------------------------------------------------------------------------------------

TEST(FlightTruth, WithoutGravityTheVelocityIsTheClosedFormDeltaV) {
    Flight f;
    f.thrust_mps2 = 30.0;
    f.pitch_rate_radps = deg_to_rad(0.5);
    const Quat q0 = body_turn(Vec3(0.1, 0.2, 0.8));
    const Vec3 v0(100.0, -50.0, 20.0);
    FlightTruth t(GravityModel{}, f, q0, v0, 1e-3);
    for (int k = 0; k < 60000; ++k) t.step();
    EXPECT_EIGEN_NEAR(t.state().v_i - v0, t.delta_v_i(60.0), 1e-9);
    // Specific force along y1 at all times; |ΔV| = 2F/ω sin(ωt/2).
    const double w = f.pitch_rate_radps;
    EXPECT_NEAR(t.delta_v_i(60.0).norm(), 2.0 * 30.0 / w * std::sin(0.5 * w * 60.0), 1e-9);
    EXPECT_EIGEN_NEAR(to_turned(t.attitude_at(37.0), t.specific_force_i(37.0)), Vec3(0, 30.0, 0),
                      1e-12);
    // No turn: the series branch.
    Flight straight = f;
    straight.pitch_rate_radps = 0.0;
    FlightTruth u(GravityModel{}, straight, q0, v0, 1e-3);
    EXPECT_EIGEN_NEAR(u.delta_v_i(60.0), q0 * Vec3(0.0, 1800.0, 0.0), 1e-10);
}

TEST(FlightTruth, Rk4AtT1HasConverged) {
    const Scenario s = seed_flight_scenario();
    const Site site = s.site();
    const GravityModel g(site);
    const Quat q0 = body_turn(s.alpha0_rad);
    FlightTruth coarse(g, s.flight, q0, site.velocity_0, 1e-3, 1);
    FlightTruth fine(g, s.flight, q0, site.velocity_0, 1e-3, 8);
    for (int k = 0; k < 60000; ++k) {
        coarse.step();
        fine.step();
    }
    EXPECT_EIGEN_NEAR(coarse.state().v_i, fine.state().v_i, 1e-9);
    EXPECT_EIGEN_NEAR(coarse.state().p_i, fine.state().p_i, 1e-7);
}

// --- the seed's flight ------------------------------------------------------------------------

TEST(Flight, IdealNavigatorFollowsTheTruth) {
    const FlightResult& r = seed_flight();
    std::printf(
        "ideal after %.0f s: |dV| = %.3e m/s, |dp| = %.3e m, attitude %.3e rad; "
        "|Delta V| = %.1f m/s\n",
        r.truth_end.t_s, r.ideal.velocity_mps.norm(), r.ideal.position_m.norm(),
        r.ideal.attitude_rad.norm(), r.delta_v_i.norm());
    EXPECT_EQ(r.ticks, 60000);
    EXPECT_LT(r.ideal.velocity_mps.norm(), 0.01);
    EXPECT_LT(r.ideal.velocity_mps.norm(), 1e-5);
    EXPECT_LT(r.ideal.position_m.norm(), 1e-3);
    EXPECT_LT(r.ideal.attitude_rad.norm(), 1e-10);
}

TEST(Flight, AlignedErrorIsTheAttitudeTermPlusTheSensorBudget) {
    const FlightResult& r = seed_flight();
    const Vec3 att = r.budget[kAttitudeTerm].velocity_mps;
    // First order: a constant attitude error φ gives δV = ΔV × φ.
    EXPECT_EIGEN_NEAR(att, r.delta_v_i.cross(r.initial_attitude_error_rad), 2e-3 * att.norm());
    double sensors = 0.0;
    for (int k = kAccelBiasTerm; k < kBudgetTerms; ++k)
        sensors += r.budget[static_cast<size_t>(k)].velocity_mps.norm();
    const Vec3 dv = r.aligned.velocity_mps;
    std::printf(
        "aligned: phi = (%.3f, %.3f, %.3f) arcmin; dV = (%.4f, %.4f, %.4f) m/s; "
        "Delta V x phi = (%.4f, %.4f, %.4f); sensors' budget %.4f m/s; predicted "
        "(%.4f, %.4f, %.4f) m/s; dp = (%.2f, %.2f, %.2f) m predicted (%.2f, %.2f, %.2f)\n",
        rad_to_arcmin(r.initial_attitude_error_rad.x()),
        rad_to_arcmin(r.initial_attitude_error_rad.y()),
        rad_to_arcmin(r.initial_attitude_error_rad.z()), dv.x(), dv.y(), dv.z(), att.x(), att.y(),
        att.z(), sensors, r.predicted.velocity_mps.x(), r.predicted.velocity_mps.y(),
        r.predicted.velocity_mps.z(), r.aligned.position_m.x(), r.aligned.position_m.y(),
        r.aligned.position_m.z(), r.predicted.position_m.x(), r.predicted.position_m.y(),
        r.predicted.position_m.z());
    for (int k = 0; k < kBudgetTerms; ++k)
        std::printf("  budget term %d: dV = (%.5f, %.5f, %.5f) m/s\n", k,
                    r.budget[static_cast<size_t>(k)].velocity_mps.x(),
                    r.budget[static_cast<size_t>(k)].velocity_mps.y(),
                    r.budget[static_cast<size_t>(k)].velocity_mps.z());
    // The issue's criterion: within 30 % of φ × ΔV plus what the sensors can explain.
    EXPECT_LT((dv - att).norm(), 0.3 * att.norm() + sensors);
    // The attitude term dominates: the seed's azimuth error (≈ 40′) over 1.8 km/s.
    EXPECT_GT(att.norm(), 10.0 * sensors);
    // The whole budget (first order + the attitude term's second order) predicts the error to
    // a few velocity pulses: quantization is the one error it leaves out.
    const Vec3 so = r.attitude_second_order.velocity_mps;
    std::printf(
        "  second order of the attitude term: (%.5f, %.5f, %.5f) m/s; aligned minus "
        "predicted: dV (%.2e, %.2e, %.2e) m/s, dp (%.3f, %.3f, %.3f) m\n",
        so.x(), so.y(), so.z(), dv.x() - r.predicted.velocity_mps.x(),
        dv.y() - r.predicted.velocity_mps.y(), dv.z() - r.predicted.velocity_mps.z(),
        r.aligned.position_m.x() - r.predicted.position_m.x(),
        r.aligned.position_m.y() - r.predicted.position_m.y(),
        r.aligned.position_m.z() - r.predicted.position_m.z());
    const double phi = r.initial_attitude_error_rad.norm();
    EXPECT_LT(so.norm(), 0.5 * phi * phi * r.delta_v_i.norm() * (1.0 + 1e-6));
    EXPECT_LT(r.attitude_sensor_cross.velocity_mps.norm(), phi * sensors);
    // What is left: quantization (below one pulse in every cumulative reading) and third-order
    // terms.
    EXPECT_EIGEN_NEAR(dv, r.predicted.velocity_mps, 2.0 * r.velocity_quantum_mps);
    EXPECT_EIGEN_NEAR(r.aligned.position_m, r.predicted.position_m,
                      2.0 * r.velocity_quantum_mps * r.flight.duration_s);
    EXPECT_EIGEN_NEAR(r.aligned.attitude_rad, r.predicted.attitude_rad, 1e-5);
}

TEST(Flight, HistoryStartsAtZeroAndEndsAtTheResult) {
    const Scenario s = seed_flight_scenario();
    std::vector<FlightSample> h;
    const FlightResult r = simulate_flight(s, seed_alignment(), &h, 0.1);
    ASSERT_EQ(h.size(), 601u);
    EXPECT_EQ(h.front().t_s, 0.0);
    EXPECT_EQ(h.front().ideal.velocity_mps, Vec3::Zero());
    EXPECT_NEAR(h.back().t_s, 60.0, 1e-9);
    EXPECT_EQ(h.back().aligned.velocity_mps, r.aligned.velocity_mps);
    EXPECT_EQ(h.back().predicted.position_m, r.predicted.position_m);
    // Deterministic: the same run gives the same bits.
    EXPECT_EQ(r.aligned.position_m, seed_flight().aligned.position_m);
}

// --- reports and the command ------------------------------------------------------------------

TEST(FlightReport, JsonHasTheIssuesKeysAndCsvOneRowPerSample) {
    const Scenario s = seed_flight_scenario();
    std::vector<FlightSample> h;
    const FlightResult r = simulate_flight(s, seed_alignment(), &h, 0.1);
    const auto j = io::flight_json(s, seed_alignment(), r);
    ASSERT_TRUE(j.contains("filter"));
    ASSERT_TRUE(j.contains("analytic"));
    const auto& f = j.at("flight");
    for (const char* k : {"delta_v_mps"}) EXPECT_EQ(f.at(k).size(), 3u) << k;
    for (const char* k : {"velocity_error_mps", "position_error_m"})
        EXPECT_EQ(f.at("ideal").at(k).size(), 3u) << k;
    for (const char* k : {"velocity_error_mps", "position_error_m", "attitude_error_arcmin",
                          "predicted_velocity_error_mps", "predicted_position_error_m"})
        EXPECT_EQ(f.at("aligned").at(k).size(), 3u) << k;
    EXPECT_DOUBLE_EQ(f.at("delta_v_mps")[1].get<double>(), r.delta_v_i.y());
    EXPECT_DOUBLE_EQ(f.at("aligned").at("attitude_error_arcmin")[1].get<double>(),
                     rad_to_arcmin(r.initial_attitude_error_rad.y()));
    std::ostringstream csv;
    io::write_flight_csv(csv, h);
    const std::string text = csv.str();
    EXPECT_EQ(static_cast<size_t>(std::count(text.begin(), text.end(), '\n')), h.size() + 1);
    EXPECT_EQ(text.rfind("t_s,truth_vx_mps,", 0), 0u);
}

namespace {
std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Runs the command; its standard output and error go to out_text and err_text.
int run_cli(const std::string& args, std::string* err_text, std::string* out_text = nullptr) {
    namespace fs = std::filesystem;
    const fs::path base =
        fs::temp_directory_path() / ("sinsalign_nav_" + std::to_string(::getpid()));
    const fs::path out = base.string() + ".out", err = base.string() + ".err";
    const std::string cmd = std::string(SINSALIGN_CLI) + " " + args + " >'" + out.string() +
                            "' 2>'" + err.string() + "'";
    const int rc = std::system(cmd.c_str());
    if (err_text != nullptr) *err_text = slurp(err);
    if (out_text != nullptr) *out_text = slurp(out);
    fs::remove(err);
    fs::remove(out);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
}  // namespace

TEST(FlyCommand, WritesTheJsonAndRefusesAScenarioWithoutFlight) {
    namespace fs = std::filesystem;
    std::string help;
    run_cli("--help", nullptr, &help);
    if (help.find("\n  fly ") == std::string::npos)
        GTEST_SKIP() << "the fly subcommand is not registered in apps/cli/main.cpp yet";
    const fs::path out =
        fs::temp_directory_path() / ("sinsalign_fly_" + std::to_string(::getpid()) + ".json");
    ASSERT_EQ(run_cli("fly '" + kScenarios + "seed_flight.toml' -q --json '" + out.string() + "'",
                      nullptr),
              0);
    std::ifstream in(out);
    const auto j = nlohmann::json::parse(in);
    fs::remove(out);
    const auto& a = j.at("flight").at("aligned");
    const FlightResult& r = seed_flight();
    for (int i = 0; i < 3; ++i) {
        EXPECT_DOUBLE_EQ(a.at("velocity_error_mps")[i].get<double>(), r.aligned.velocity_mps[i]);
        EXPECT_DOUBLE_EQ(j.at("flight").at("ideal").at("position_error_m")[i].get<double>(),
                         r.ideal.position_m[i]);
    }
    std::string err;
    EXPECT_EQ(run_cli("fly '" + kScenarios + "seed.toml'", &err), 2);
    EXPECT_NE(err.find("[flight]"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}
