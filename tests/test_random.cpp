// Random numbers, random sensor errors and dispersion sampling (issue 6).
//
// Statistical checks use explicit bounds: a sample mean of n draws of variance v has standard
// error √(v/n); a sample variance of n normal draws has relative standard error √(2/(n−1)).
// Every bound below is 5 such standard errors (a false failure about once in 2·10⁶ runs of a
// check); the seeds are fixed, so each check is deterministic anyway.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/readings.hpp"
#include "sinsalign/sim/dispersion.hpp"

using namespace sinsalign;

namespace {

struct Moments {
    double mean = 0, var = 0, skew = 0, kurt = 0;
};
Moments moments(const std::vector<double>& v) {
    Moments m;
    const double n = static_cast<double>(v.size());
    for (double x : v) m.mean += x;
    m.mean /= n;
    double m2 = 0, m3 = 0, m4 = 0;
    for (double x : v) {
        const double d = x - m.mean;
        m2 += d * d;
        m3 += d * d * d;
        m4 += d * d * d * d;
    }
    m.var = m2 / (n - 1.0);
    m2 /= n;
    m.skew = (m3 / n) / std::pow(m2, 1.5);
    m.kurt = (m4 / n) / (m2 * m2);
    return m;
}

}  // namespace

TEST(Random, SplitMix64MatchesTheReferenceSequence) {
    // The reference generator seeded with 0 outputs mix(γ), mix(2γ), ...; its published first two
    // outputs are 0xe220a8397b1dcdaf and 0x6e789e6aa1b965f4.
    EXPECT_EQ(splitmix64(0), 0xe220a8397b1dcdafULL);
    EXPECT_EQ(splitmix64(0x9e3779b97f4a7c15ULL), 0x6e789e6aa1b965f4ULL);
}

TEST(Random, Mt19937_64IsTheStandardEngine) {
    // [rand.predef]: the 10000th output of a default-constructed mt19937_64.
    std::mt19937_64 e;
    e.discard(9999);
    EXPECT_EQ(e(), 9981545732273789042ULL);
}

TEST(Random, RunStreamSeedsAreDistinctAndDependOnBoth) {
    std::set<std::uint64_t> seen;
    for (std::uint64_t s : {0ULL, 1ULL, 2ULL, 12345ULL, ~0ULL})
        for (std::uint64_t k = 0; k < 2000; ++k) seen.insert(run_stream_seed(s, k));
    EXPECT_EQ(seen.size(), 5u * 2000u);
    EXPECT_NE(run_stream_seed(1, 2), run_stream_seed(2, 1));
    EXPECT_EQ(run_stream_seed(7, 3), run_stream_seed(7, 3));
}

TEST(Random, SameSeedSameBitsAndFrozenValues) {
    Rng a(42), b(42), c(43);
    for (int i = 0; i < 1000; ++i) {
        const double x = a.normal();
        EXPECT_EQ(x, b.normal());
        if (i == 0) {
            EXPECT_NE(x, c.normal());
        }
    }
    // Frozen first values of the stream seeded with 42: the sampler is ours (top 53 bits of
    // mt19937_64, Marsaglia's polar method), so they are the same with any standard library.
    Rng r(42);
    EXPECT_EQ(r.normal(), 0x1.4b37d0b4daa8fp+0);
    EXPECT_EQ(r.normal(), 0x1.68f438d8aec29p-1);
    EXPECT_EQ(r.normal(), 0x1.978762f4a05dcp-2);
    EXPECT_EQ(r.normal(), -0x1.25efc127557c4p-1);
    Rng u(42);
    EXPECT_EQ(u.uniform(), 0x1.82a3befaddcbcp-1);
}

TEST(Random, UniformIsOnTheHalfOpenInterval) {
    Rng r(7);
    const int n = 200000;
    std::vector<double> v(n);
    for (double& x : v) {
        x = r.uniform();
        ASSERT_GE(x, 0.0);
        ASSERT_LT(x, 1.0);
    }
    const Moments m = moments(v);
    EXPECT_NEAR(m.mean, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / n));
    EXPECT_NEAR(m.var, 1.0 / 12.0, 5.0 * std::sqrt(1.0 / 180.0 / n));  // Var of (u − ½)² = 1/180
    for (int i = 0; i < 100000; ++i) {
        const double p = r.uniform(-std::numbers::pi, std::numbers::pi);
        ASSERT_GE(p, -std::numbers::pi);
        ASSERT_LT(p, std::numbers::pi);
    }
}

TEST(Random, NormalHasStandardMoments) {
    Rng r(2024);
    const int n = 400000;
    std::vector<double> v(n);
    int beyond3 = 0;
    for (double& x : v) {
        x = r.normal();
        if (std::fabs(x) > 3.0) ++beyond3;
    }
    const Moments m = moments(v);
    EXPECT_NEAR(m.mean, 0.0, 5.0 / std::sqrt(n));
    EXPECT_NEAR(m.var, 1.0, 5.0 * std::sqrt(2.0 / (n - 1)));
    EXPECT_NEAR(m.skew, 0.0, 5.0 * std::sqrt(6.0 / n));
    EXPECT_NEAR(m.kurt, 3.0, 5.0 * std::sqrt(24.0 / n));
    // P(|x| > 3) = 0.0026998
    const double p = 0.0026997960632601866;
    EXPECT_NEAR(beyond3 / static_cast<double>(n), p, 5.0 * std::sqrt(p * (1 - p) / n));
    // consecutive values (the two of a polar pair) are uncorrelated
    double c = 0;
    for (int i = 0; i + 1 < n; i += 2) c += v[i] * v[i + 1];
    EXPECT_NEAR(c / (n / 2), 0.0, 5.0 / std::sqrt(n / 2));
}

TEST(Random, WrapPi) {
    const double pi = std::numbers::pi;
    EXPECT_EQ(wrap_pi(0.3), 0.3);
    EXPECT_EQ(wrap_pi(pi), pi);
    EXPECT_NEAR(wrap_pi(-pi), pi, 1e-15);
    EXPECT_NEAR(wrap_pi(3.0 * pi / 2.0), -pi / 2.0, 1e-15);
    EXPECT_NEAR(wrap_pi(-7.0 * pi / 2.0), pi / 2.0, 1e-14);
}

TEST(Random, GaussMarkovIntegralFactor) {
    // closed form for moderate x, and the series and the closed form agree at the switch
    const auto closed = [](double x) {
        return x + 2.0 * std::expm1(-x) - 0.5 * std::expm1(-2.0 * x);
    };
    EXPECT_NEAR(gauss_markov_integral_factor(1.0),
                1.0 - 2.0 * (1.0 - std::exp(-1.0)) + 0.5 * (1.0 - std::exp(-2.0)), 1e-15);
    EXPECT_NEAR(gauss_markov_integral_factor(0.05) / closed(0.05), 1.0, 1e-11);
    EXPECT_NEAR(gauss_markov_integral_factor(0.0499999999) / closed(0.0499999999), 1.0, 1e-11);
    // small x: x³/3 − x⁴/4
    const double x = 1e-4;
    EXPECT_NEAR(gauss_markov_integral_factor(x) / (x * x * x / 3.0 - x * x * x * x / 4.0), 1.0,
                1e-8);
    EXPECT_GT(gauss_markov_integral_factor(1e-9), 0.0);
    // large x: Var ∫ b → 2σ²τ T (a white noise of PSD 2σ²τ)
    EXPECT_NEAR(gauss_markov_integral_factor(1e4) / 1e4, 1.0, 2e-4);
}

TEST(RandomSensorErrors, OffByDefaultDrawsNothingAndChangesNothing) {
    Rng r(5), ref(5);
    RandomSensorErrors n(RandomErrors{}, 1e-3, r);
    EXPECT_FALSE(n.active());
    Array6 x;
    x << 1, 2, 3, 4, 5, 6;
    const Array6 x0 = x;
    for (int i = 0; i < 100; ++i) n.add(x);
    EXPECT_TRUE((x == x0).all());
    EXPECT_EQ(r.bits(), ref.bits());  // the stream is untouched
    static_assert(noexcept(n.add(x)), "the per-tick hook must not throw");
}

TEST(RandomSensorErrors, RejectsBadParameters) {
    Rng r(1);
    RandomErrors e;
    e.gyro_bias_instability_radps = 1e-6;  // τ = 0
    EXPECT_THROW(RandomSensorErrors(e, 1e-3, r), std::invalid_argument);
    e = RandomErrors{};
    e.accel_vrw_mpsprs = -1.0;
    EXPECT_THROW(RandomSensorErrors(e, 1e-3, r), std::invalid_argument);
    e = RandomErrors{};
    e.gyro_arw_radprs = std::nan("");
    EXPECT_THROW(RandomSensorErrors(e, 1e-3, r), std::invalid_argument);
    EXPECT_THROW(RandomSensorErrors(RandomErrors{}, 0.0, r), std::invalid_argument);
}

TEST(RandomSensorErrors, WhiteNoiseIsARandomWalkOfTheCumulativeValue) {
    // Var W(K T1) = N² K T1 on every channel, each with its own N; channels independent.
    RandomErrors e;
    e.gyro_arw_radprs = units::deg_rth_to_rad_rts(0.01);
    e.accel_vrw_mpsprs = units::mps_rth_to_mps_rts(0.05);
    const double t1 = 1e-3;
    const int paths = 3000, ticks = 400;
    std::vector<double> end[6];
    std::vector<double> half_cross;  // W(K/2) · (W(K) − W(K/2)): independent increments
    Rng r(99);
    for (int p = 0; p < paths; ++p) {
        RandomSensorErrors n(e, t1,
                             Rng(r.bits()));  // each path its own stream (the object owns it)
        Array6 w_half = Array6::Zero();
        for (int k = 1; k <= ticks; ++k) {
            Array6 x = Array6::Zero();
            n.add(x);
            if (k == ticks / 2) w_half = x;
            if (k == ticks) {
                for (int i = 0; i < 6; ++i) end[i].push_back(x[i]);
                half_cross.push_back(w_half[0] * (x[0] - w_half[0]));
            }
        }
    }
    for (int i = 0; i < 6; ++i) {
        const double nn = i < 3 ? e.gyro_arw_radprs : e.accel_vrw_mpsprs;
        const double expect = nn * nn * ticks * t1;
        const Moments m = moments(end[i]);
        EXPECT_NEAR(m.var / expect, 1.0, 5.0 * std::sqrt(2.0 / (paths - 1))) << "channel " << i;
        EXPECT_NEAR(m.mean, 0.0, 5.0 * std::sqrt(expect / paths));
    }
    const double half = e.gyro_arw_radprs * e.gyro_arw_radprs * ticks / 2 * t1;
    EXPECT_NEAR(moments(half_cross).mean / half, 0.0, 5.0 / std::sqrt(paths));
}

TEST(RandomSensorErrors, GaussMarkovIsStationaryAndItsIntegralHasTheExactVariance) {
    // b stationary N(0, σ²) with correlation e^{−t/τ}; Var ∫_0^t b = 2σ²τ²(t/τ − 1 + e^{−t/τ})
    // for a stationary start. τ = 20 T1 so that a few hundred ticks cover several τ.
    RandomErrors e;
    e.gyro_bias_instability_radps = units::degph_to_radps(0.05);
    e.gyro_bias_correlation_s = 0.02;
    e.accel_bias_instability_mps2 = 2e-4;
    e.accel_bias_correlation_s = 0.5;
    const double t1 = 1e-3;
    const int paths = 4000, ticks = 100;
    std::vector<double> b0[2], b_end[2], prod[2], integral[2];
    Rng r(123);
    for (int p = 0; p < paths; ++p) {
        RandomSensorErrors n(e, t1, Rng(r.bits()));  // each path its own stream
        const Array6 start = n.bias();
        Array6 x = Array6::Zero();
        for (int k = 0; k < ticks; ++k) {
            x.setZero();
            n.add(x);
        }
        const Array6 b = n.bias();
        for (int c = 0; c < 2; ++c) {
            const int i = c == 0 ? 0 : 3;
            b0[c].push_back(start[i]);
            b_end[c].push_back(b[i]);
            prod[c].push_back(start[i] * b[i]);
            integral[c].push_back(x[i]);
        }
    }
    for (int c = 0; c < 2; ++c) {
        const double sigma = c == 0 ? e.gyro_bias_instability_radps : e.accel_bias_instability_mps2;
        const double tau = c == 0 ? e.gyro_bias_correlation_s : e.accel_bias_correlation_s;
        const double t = ticks * t1;
        const double tol = 5.0 * std::sqrt(2.0 / (paths - 1));
        EXPECT_NEAR(moments(b0[c]).var / (sigma * sigma), 1.0, tol) << c;
        EXPECT_NEAR(moments(b_end[c]).var / (sigma * sigma), 1.0, tol) << c;
        // E[b(0) b(t)] = σ² e^{−t/τ}; the product of two unit normals with correlation ρ has
        // variance 1 + ρ², so the standard error of its mean is σ²√((1 + ρ²)/n)
        const double rho = std::exp(-t / tau);
        EXPECT_NEAR(moments(prod[c]).mean / (sigma * sigma), rho,
                    5.0 * std::sqrt((1 + rho * rho) / paths))
            << c;
        const double var_i = 2.0 * sigma * sigma * tau * tau * (t / tau - 1.0 + std::exp(-t / tau));
        EXPECT_NEAR(moments(integral[c]).var / var_i, 1.0, tol) << c;
    }
}

TEST(Dispersion, ZeroSpreadsGiveTheNominalAndAFixedNumberOfDraws) {
    Scenario s;
    s.pulses.accel_mps = 1e-3;  // a valid nominal: apply_dispersion validates the drawn scenario
    s.pulses.gyro_rad = 4.8e-7;
    s.accel.bias = Vec3(1e-3, 2e-3, 3e-3);
    s.gyro.bias = Vec3(1e-7, 2e-7, 3e-7);
    s.alpha0_rad = Vec3(0.1, -3.1, 0.8);
    s.disturbance_phase_rad = Vec3(0.1, 0.2, 0.3);
    Rng a(17), b(17);
    const DispersedValues v = sample_dispersion(s, a);
    EXPECT_TRUE(v.accel_bias_mps2 == s.accel.bias);
    EXPECT_TRUE(v.gyro_drift_radps == s.gyro.bias);
    EXPECT_TRUE(v.alpha0_rad == s.alpha0_rad);
    EXPECT_TRUE(v.phase_rad == s.disturbance_phase_rad);
    Scenario d = s;  // every spread on: the same number of draws
    d.dispersion.accel_bias_sigma_mps2 = Vec3::Constant(1e-3);
    d.dispersion.gyro_drift_sigma_radps = Vec3::Constant(1e-7);
    d.dispersion.accel_scale_sigma = Vec3::Constant(1e-4);
    d.dispersion.gyro_scale_sigma = Vec3::Constant(1e-4);
    d.dispersion.alpha0_sigma_rad = Vec3::Constant(1e-3);
    d.dispersion.phase_uniform = true;
    (void)sample_dispersion(d, b);
    EXPECT_EQ(a.bits(), b.bits());
    // apply_dispersion puts every value in its place
    const Scenario t = apply_dispersion(s, v, 0, 0);
    EXPECT_TRUE(t.accel.bias == v.accel_bias_mps2);
    EXPECT_TRUE(t.gyro.scale_error == v.gyro_scale_error);
    EXPECT_TRUE(t.disturbance_phase_rad == v.phase_rad);
}

TEST(Dispersion, SpreadsHaveTheirSigmasAndPhasesAreUniform) {
    Scenario s;
    s.accel.bias = Vec3::Constant(1e-3);
    s.gyro.scale_error = Vec3::Constant(2e-4);
    s.alpha0_rad = Vec3(0.1, 0.15, 0.8);
    const Vec3 sa(1e-3, 2e-3, 5e-4);
    s.dispersion.accel_bias_sigma_mps2 = sa;
    s.dispersion.gyro_scale_sigma = Vec3(1e-4, 0, 0);
    s.dispersion.alpha0_sigma_rad = Vec3(0, 1e-2, 0);
    s.dispersion.phase_uniform = true;
    const int n = 20000;
    std::vector<double> ax[3], gs, ay, ph[3];
    Rng r(31337);
    for (int k = 0; k < n; ++k) {
        const DispersedValues v = sample_dispersion(s, r);
        for (int i = 0; i < 3; ++i) ax[i].push_back(v.accel_bias_mps2[i]);
        gs.push_back(v.gyro_scale_error.x());
        ay.push_back(v.alpha0_rad.y());
        for (int i = 0; i < 3; ++i) {
            ASSERT_GE(v.phase_rad[i], -std::numbers::pi);
            ASSERT_LT(v.phase_rad[i], std::numbers::pi);
            ph[i].push_back(v.phase_rad[i]);
        }
        ASSERT_EQ(v.gyro_scale_error.y(), 2e-4);  // zero spread: exactly nominal
        ASSERT_EQ(v.alpha0_rad.x(), 0.1);
    }
    const double tol = 5.0 * std::sqrt(2.0 / (n - 1));
    for (int i = 0; i < 3; ++i) {
        const Moments m = moments(ax[i]);
        EXPECT_NEAR(std::sqrt(m.var) / sa[i], 1.0, tol / 2.0);  // σ's relative error is half
        EXPECT_NEAR(m.mean, 1e-3, 5.0 * sa[i] / std::sqrt(n));
        const Moments p = moments(ph[i]);
        const double pi2 = std::numbers::pi * std::numbers::pi;
        EXPECT_NEAR(p.mean, 0.0, 5.0 * std::sqrt(pi2 / 3.0 / n));
        EXPECT_NEAR(p.var, pi2 / 3.0, 5.0 * std::sqrt(4.0 * pi2 * pi2 / 45.0 / n));
    }
    EXPECT_NEAR(std::sqrt(moments(gs).var) / 1e-4, 1.0, tol / 2.0);
    EXPECT_NEAR(std::sqrt(moments(ay).var) / 1e-2, 1.0, tol / 2.0);
}
