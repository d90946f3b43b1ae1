// Noise identification from a static record (issue 24): the streamed overlapping Allan variance
// against a direct computation written here, the Gauss-Markov AVAR against its limits, and the
// fit against simulated records of known white noise, Gauss-Markov bias and rate random walk,
// made by the simulator's own random sensor errors (sim/random.hpp, the noise of
// `simulate --raw`). The tolerances are those of docs/noise.md: ARW and VRW within 5 %, the
// Gauss-Markov σ within 20 % on records of ≥ 100 correlation times.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/allan.hpp"
#include "sinsalign/sim/random.hpp"

using namespace sinsalign;

namespace {

// The overlapping AVAR written out: θ the cumulative values (θ_0 = 0), cluster m, overlap
// step s (1 = full overlap).
double direct_avar(const std::vector<double>& theta, long m, long s, double t1) {
    double sum = 0.0;
    long n = 0;
    for (long k = 0; k + 2 * m < static_cast<long>(theta.size()); k += s, ++n) {
        const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
        sum += d * d;
    }
    const double tau = static_cast<double>(m) * t1;
    return sum / (2.0 * tau * tau * static_cast<double>(n));
}

struct Record {
    double t1_s = 0.01;
    std::vector<AllanAccumulator> acc;
    std::vector<std::vector<double>> prefix;  ///< the first increments, for detect_quantum
};

// A static record: constant rates (the Earth rate, gravity) plus the simulator's random errors,
// the cumulative values rounded down to the pulse weights (0: no rounding), fed as increments.
Record simulate_record(const RandomErrors& r, double duration_s, std::uint64_t seed,
                       double gyro_q = 0.0, double accel_q = 0.0, double t1 = 0.01) {
    Record rec;
    rec.t1_s = t1;
    rec.acc.assign(6, AllanAccumulator(t1));
    rec.prefix.resize(6);
    RandomSensorErrors noise(r, t1, Rng(seed));
    const Eigen::Array<double, 6, 1> rate =
        (Eigen::Array<double, 6, 1>() << 5.1e-5, 3.2e-5, -2.0e-5, 0.7, 9.7, -0.9).finished();
    Eigen::Array<double, 6, 1> prev = Eigen::Array<double, 6, 1>::Zero();
    const long ticks = std::lround(duration_s / t1);
    for (long k = 1; k <= ticks; ++k) {
        Eigen::Array<double, 6, 1> cum = rate * (static_cast<double>(k) * t1);
        noise.add(cum);
        for (int c = 0; c < 6; ++c) {
            const double q = c < 3 ? gyro_q : accel_q;
            if (q > 0) cum[c] = std::floor(cum[c] / q) * q;
            const double inc = cum[c] - prev[c];
            rec.acc[c].add(inc);
            if (rec.prefix[c].size() < 20000) rec.prefix[c].push_back(inc);
        }
        prev = cum;
    }
    return rec;
}

NoiseFit fit_channel(const Record& rec, int c) {
    NoiseFitOptions o;
    o.quantum = detect_quantum(rec.prefix[c]);
    return fit_noise(rec.acc[c].curve(), o);
}

RandomErrors tactical(double tau_s) {
    RandomErrors r;
    r.gyro_arw_radprs = units::deg_rth_to_rad_rts(0.1);
    r.accel_vrw_mpsprs = units::mps_rth_to_mps_rts(0.03);
    r.gyro_bias_instability_radps = units::degph_to_radps(3.0);
    r.gyro_bias_correlation_s = tau_s;
    r.accel_bias_instability_mps2 = 3e-4;
    r.accel_bias_correlation_s = tau_s;
    return r;
}

}  // namespace

TEST(Allan, GaussMarkovAvarHasItsLimitsAndPeak) {
    // T ≪ τc: a rate random walk K² = 2σ²/τc, AVAR = (2/3) T/τc; T ≫ τc: white of PSD 2σ²τc.
    EXPECT_NEAR(gauss_markov_avar(1e-4, 1.0) / (2.0 / 3.0 * 1e-4), 1.0, 1e-4);
    // the series branch against the closed form in long double
    for (long double x : {5e-4L, 9e-4L}) {
        const long double closed = (2 * x - 3 + 4 * std::exp(-x) - std::exp(-2 * x)) / (x * x);
        EXPECT_NEAR(gauss_markov_avar(static_cast<double>(x), 1.0) / static_cast<double>(closed),
                    1.0, 1e-7);
    }
    EXPECT_NEAR(gauss_markov_avar(1e4, 1.0) / (2.0 / 1e4), 1.0, 2e-4);
    // the series (x < 1e-3) and the closed form meet
    EXPECT_NEAR(gauss_markov_avar(0.99999e-3, 1.0) / gauss_markov_avar(1.00001e-3, 1.0), 1.0, 1e-4);
    // the peak of the ADEV: 0.6174 σ at T = 1.893 τc
    double best = 0.0, at = 0.0;
    for (double x = 1.0; x < 3.0; x += 1e-4)
        if (gauss_markov_avar(x, 1.0) > best) best = gauss_markov_avar(x, 1.0), at = x;
    EXPECT_NEAR(at, 1.893, 2e-3);
    EXPECT_NEAR(std::sqrt(best), 0.6174, 1e-4);
}

TEST(Allan, StreamedCurveEqualsTheDirectSums) {
    Rng rng(7);
    const double t1 = 0.01;
    std::vector<double> theta{0.0};
    AllanAccumulator acc(t1);
    for (int k = 0; k < 50000; ++k) {
        const double inc = 1e-3 + 1e-5 * rng.normal();
        acc.add(inc);
        theta.push_back(theta.back() + inc);
    }
    const AllanCurve c = acc.curve();
    ASSERT_GT(c.tau_s.size(), 30u);
    for (std::size_t i = 0; i < c.tau_s.size(); ++i) {
        const long m = std::lround(c.tau_s[i] / t1);
        long step = 1;  // level j serves m = 2^j r with step 2^j, r in {40, 50, 63}
        while (m / step > 63) step *= 2;
        const double want = direct_avar(theta, m, step, t1);
        EXPECT_NEAR(c.avar[i] / want, 1.0, 1e-6) << "m = " << m << ", step " << step;
    }
    // white noise: AVAR = N²/T1 / m at every cluster, here N² = (1e-5)² / t1 per tick
    EXPECT_NEAR(c.avar[0] / (1e-10 / (t1 * t1)), 1.0, 0.03);
}

TEST(Allan, ConstantRateDoesNotChangeTheCurve) {
    // The accumulator removes the first increment as a ramp: a rate of 9.8 m/s² over a long
    // record leaves the second differences as they are.
    Rng a(3), b(3);
    AllanAccumulator small(0.001), large(0.001);
    for (int k = 0; k < 400000; ++k) {
        const double n1 = 1e-6 * a.normal(), n2 = 1e-6 * b.normal();
        small.add(n1);
        large.add(9.8e-3 + n2);
    }
    const AllanCurve c1 = small.curve(), c2 = large.curve();
    ASSERT_EQ(c1.avar.size(), c2.avar.size());
    for (std::size_t i = 0; i < c1.avar.size(); ++i)
        EXPECT_NEAR(c2.avar[i] / c1.avar[i], 1.0, 1e-6) << "T = " << c1.tau_s[i];
}

TEST(Allan, DetectsThePulseWeight) {
    std::vector<double> counts;
    for (int k = 0; k < 1000; ++k) counts.push_back((70 + k % 3) * 1e-3);
    EXPECT_NEAR(detect_quantum(counts), 1e-3, 1e-15);
    std::vector<double> cont;
    Rng rng(1);
    for (int k = 0; k < 1000; ++k) cont.push_back(rng.normal());
    EXPECT_EQ(detect_quantum(cont), 0.0);
}

TEST(NoiseFit, RecoversWhiteNoiseAndGaussMarkovBias) {
    // 2 h at 100 Hz, τc = 24 s: 300 correlation times (σ̂ of the GM: √(τc/2L) = 4 %).
    const RandomErrors r = tactical(24.0);
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        const Record rec = simulate_record(r, 7200.0, seed);
        for (int c = 0; c < 6; ++c) {
            const NoiseFit f = fit_channel(rec, c);
            const bool gyro = c < 3;
            const double n = gyro ? r.gyro_arw_radprs : r.accel_vrw_mpsprs;
            const double s = gyro ? r.gyro_bias_instability_radps : r.accel_bias_instability_mps2;
            ASSERT_TRUE(f.fitted);
            EXPECT_TRUE(f.fits_model) << f.chi2_per_dof;
            EXPECT_NEAR(f.white / n, 1.0, 0.05) << "seed " << seed << " channel " << c;
            EXPECT_NEAR(f.gm_sigma / s, 1.0, 0.20) << "seed " << seed << " channel " << c;
            EXPECT_GT(f.gm_correlation_s, 24.0 / 2.0);
            EXPECT_LT(f.gm_correlation_s, 24.0 * 2.0);
            // each result's σ covers its error (3 σ)
            EXPECT_LT(std::abs(f.white - n), 3.0 * f.white_sigma) << "channel " << c;
            EXPECT_LT(std::abs(f.gm_sigma - s), 3.0 * f.gm_sigma_sigma) << "channel " << c;
        }
    }
}

TEST(NoiseFit, WhiteNoiseUnderCoarsePulsesAndNoBias) {
    // 1 h at 100 Hz, white noise only, the seed's pulse weights 0.1″ and 1e-3 m/s: the fit starts
    // where the rounding is below half of the AVAR and finds no Gauss-Markov bias of any size.
    RandomErrors r;
    r.gyro_arw_radprs = units::deg_rth_to_rad_rts(0.1);
    r.accel_vrw_mpsprs = units::mps_rth_to_mps_rts(0.03);
    const Record rec = simulate_record(r, 3600.0, 11, 0.1 * units::kRadPerArcsec, 1e-3);
    for (int c = 0; c < 6; ++c) {
        const NoiseFit f = fit_channel(rec, c);
        const double n = c < 3 ? r.gyro_arw_radprs : r.accel_vrw_mpsprs;
        EXPECT_NEAR(f.white / n, 1.0, 0.05) << "channel " << c;
        EXPECT_LT(std::abs(f.white - n), 3.0 * f.white_sigma) << "channel " << c;
        // the rounding's AVAR q²/(4T²) equals the white N²/T at T = q²/(4N²) = 1 s
        if (c >= 3) {
            EXPECT_GT(f.from_s, 0.8) << "the accelerometers' rounding is skipped";
        }
        if (f.gm_sigma > 0) {
            EXPECT_LT(f.gm_sigma, 3.0 * f.gm_sigma_sigma) << "a GM of no significance";
        }
    }
}

TEST(NoiseFit, ASlowBiasIsARateRandomWalk) {
    // τc = 20000 s on a 2 h record: the GM's peak is not seen; the fit reports its low-T form, a
    // rate random walk K = σ √(2/τc), never a GM with a made-up correlation time inside.
    const RandomErrors r = tactical(20000.0);
    const Record rec = simulate_record(r, 7200.0, 5);
    int found = 0;
    for (int c = 0; c < 6; ++c) {
        const NoiseFit f = fit_channel(rec, c);
        const double s = c < 3 ? r.gyro_bias_instability_radps : r.accel_bias_instability_mps2;
        const double k = s * std::sqrt(2.0 / 20000.0);
        EXPECT_NEAR(f.white / (c < 3 ? r.gyro_arw_radprs : r.accel_vrw_mpsprs), 1.0, 0.05);
        if (f.random_walk > 0) {
            ++found;
            EXPECT_GT(f.random_walk / k, 0.4) << "channel " << c;
            EXPECT_LT(f.random_walk / k, 2.0) << "channel " << c;
        }
    }
    EXPECT_GE(found, 4);
}

TEST(NoiseFit, TooShortARecordIsNotFitted) {
    AllanAccumulator acc(0.01);
    Rng rng(1);
    for (int k = 0; k < 20; ++k) acc.add(rng.normal());
    const NoiseFit f = fit_noise(acc.curve(), NoiseFitOptions{});
    EXPECT_FALSE(f.fitted);
    EXPECT_EQ(f.white, 0.0);
}

TEST(NoiseFit, AFitDoesNotDependOnTheFitsBeforeIt) {
    // The fit keeps the τc grid and Gauss-Markov columns of a set of points for the next channel
    // of the same curve (noise_fit.cpp): each fit must be the same, bit for bit, whatever was
    // fitted before it on the thread (another record's curve between, the channels reversed).
    const Record a = simulate_record(tactical(10.0), 1200.0, 7, 0.0, 1e-3);
    const Record b = simulate_record(tactical(10.0), 900.0, 8);
    std::vector<NoiseFit> alone;
    for (int c = 0; c < 6; ++c) alone.push_back(fit_channel(a, c));
    for (int c = 5; c >= 0; --c) {
        (void)fit_channel(b, (c + 1) % 6);
        const NoiseFit f = fit_channel(a, c), &g = alone[static_cast<std::size_t>(c)];
        ASSERT_TRUE(g.fitted) << c;
        EXPECT_EQ(f.fitted, g.fitted) << c;
        EXPECT_EQ(f.model, g.model) << c;
        EXPECT_EQ(f.quantization, g.quantization) << c;
        EXPECT_EQ(f.quantization_sigma, g.quantization_sigma) << c;
        EXPECT_EQ(f.white, g.white) << c;
        EXPECT_EQ(f.white_sigma, g.white_sigma) << c;
        EXPECT_EQ(f.gm_sigma, g.gm_sigma) << c;
        EXPECT_EQ(f.gm_sigma_sigma, g.gm_sigma_sigma) << c;
        EXPECT_EQ(f.gm_correlation_s, g.gm_correlation_s) << c;
        EXPECT_EQ(f.random_walk, g.random_walk) << c;
        EXPECT_EQ(f.random_walk_sigma, g.random_walk_sigma) << c;
        EXPECT_EQ(f.from_s, g.from_s) << c;
        EXPECT_EQ(f.points, g.points) << c;
        EXPECT_EQ(f.chi2_per_dof, g.chi2_per_dof) << c;
    }
}
