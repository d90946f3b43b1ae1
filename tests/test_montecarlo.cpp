// Monte Carlo campaigns (issue 6): the sample against the linearized prediction, white gyro noise
// against ARW/(Ω cos(φ+μ)·√T_eff), reproducibility and thread independence, the reports and
// the command.
//
// The statistical bound used throughout: the sample standard deviation s of n normal draws has
// a relative standard error ≈ 1/√(2(n − 1)), 5.0 % for n = 200; a 20 % tolerance on s/σ is
// therefore a 4σ bound (a false failure about once in 16 000 seeds — and the seeds are fixed,
// so the tests are deterministic).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "io/montecarlo_report.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/observers.hpp"
#include "sinsalign/sim/montecarlo.hpp"

using namespace sinsalign;

namespace {

const std::string kSrc = SINSALIGN_SOURCE_DIR;

Scenario seed_case() { return io::load_scenario(kSrc + "/scenarios/seed.toml"); }

/// The relative standard error of the sample std of n normal draws.
double std_rel_error(long n) { return 1.0 / std::sqrt(2.0 * static_cast<double>(n - 1)); }

/// The same for draws of kurtosis κ (3 for a normal): Var s² ≈ (κ − 1) σ⁴ / n, so s has a
/// relative standard error √((κ − 1) / (4 (n − 1))).
double std_rel_error(long n, double kurtosis) {
    return std::sqrt((kurtosis - 1.0) / (4.0 * static_cast<double>(n - 1)));
}

/// The sample kurtosis of error i (filter or analytic).
double kurtosis(const std::vector<McRun>& runs, int i, bool analytic) {
    const double n = static_cast<double>(runs.size());
    double mean = 0.0;
    for (const McRun& r : runs) mean += analytic ? r.analytic[i] : r.filter[i];
    mean /= n;
    double m2 = 0.0, m4 = 0.0;
    for (const McRun& r : runs) {
        const double d = (analytic ? r.analytic[i] : r.filter[i]) - mean;
        m2 += d * d;
        m4 += d * d * d * d;
    }
    m2 /= n;
    return m2 > 0.0 ? m4 / n / (m2 * m2) : 3.0;
}

bool same_bits(const McRun& a, const McRun& b) {
    return a.index == b.index && a.stream_seed == b.stream_seed && (a.filter == b.filter).all() &&
           (a.analytic == b.analytic).all() &&
           a.values.accel_bias_mps2 == b.values.accel_bias_mps2 &&
           a.values.gyro_drift_radps == b.values.gyro_drift_radps &&
           a.values.alpha0_rad == b.values.alpha0_rad && a.values.phase_rad == b.values.phase_rad;
}

std::string read_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

}  // namespace

TEST(MonteCarlo, DispersionSampleMatchesTheLinearizedPrediction) {
    // Done-when of issue 6: 200 runs around the seed's case with accelerometer bias σ = 1e-3 m/s²
    // and drift σ = 0.1 °/h on every axis; every error's sample std agrees with the prediction,
    // for the filter and for the analytic solution, and the sample mean with the predicted mean.
    //
    // The bound is 4 standard errors of the sample std. For a normally distributed error that is
    // 4/√(2·199) = 20 %: α_x, α_y, α_z and ε_y3 are normal here (kurtosis 3.00 ± 0.01 over 2·10⁵
    // analytic samples). Δâ_y0 − Δa_y0^Σ = |a| − g − Δa_y0 is quadratic in the horizontal
    // accelerometer error ((Δa_h)²/2g is as large as its linear term: kurtosis 7.0) and ε_x3 has
    // a quadratic part from the azimuth error (kurtosis 4.9); their sample std scatters more, and
    // the bound is 4 √((κ − 1)/(4·199)) with the sample kurtosis κ (≈ 35 % and 28 %). The
    // prediction itself is checked to 1-2 % on a large sample by the next test.
    Scenario s = seed_case();
    s.dispersion.accel_bias_sigma_mps2 = Vec3::Constant(1e-3);
    s.dispersion.gyro_drift_sigma_radps = Vec3::Constant(units::degph_to_radps(0.1));
    CampaignOptions o;
    o.runs = 200;
    o.seed = 20100601;
    o.threads = 2;
    const Campaign c = run_campaign(s, o);
    const McPrediction& p = c.prediction;
    ASSERT_NEAR(4.0 * std_rel_error(o.runs), 0.2, 0.002);
    ASSERT_NEAR(std_rel_error(o.runs, 3.0), std_rel_error(o.runs), 1e-15);
    for (int i = 0; i < kMcErrorCount; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const char* name = io::kMcErrorNames[i];
        const double u = io::mc_error_unit(i);
        ASSERT_GT(p.std_total[i], 0.0) << name;
        EXPECT_EQ(p.std_random[i], 0.0) << name;
        const double kf = kurtosis(c.results, i, false), ka = kurtosis(c.results, i, true);
        const double bound_f = 4.0 * std_rel_error(o.runs, std::max(3.0, kf));
        const double bound_a = 4.0 * std_rel_error(o.runs, std::max(3.0, ka));
        const double rf = c.filter_stats[k].std / p.std_total[i];
        const double ra = c.analytic_stats[k].std / p.std_total[i];
        std::printf(
            "  %-15s sample std %11.5g (analytic %11.5g), predicted %11.5g (linear %11.5g): "
            "ratio %.3f, kurtosis %.2f, bound %.0f %%\n",
            name, c.filter_stats[k].std * u, c.analytic_stats[k].std * u, p.std_total[i] * u,
            p.std_dispersion_linear[i] * u, rf, kf, 100.0 * bound_f);
        EXPECT_NEAR(rf, 1.0, bound_f) << name;
        EXPECT_NEAR(ra, 1.0, bound_a) << name;
        EXPECT_NEAR(c.analytic_stats[k].mean, p.mean[i], 4.0 * p.std_total[i] / std::sqrt(o.runs))
            << name;
    }
    // The errors that are normal meet the plain 20 % bound.
    for (int i : {kErrAlphaX, kErrAlphaY, kErrAlphaZ, kErrEps3Y})
        EXPECT_NEAR(c.filter_stats[static_cast<std::size_t>(i)].std / p.std_total[i], 1.0, 0.2)
            << io::kMcErrorNames[i];
    // The closed-form oracles behind the Jacobian: a level error is the horizontal accelerometer
    // error over g, so σ(α_z) ≈ σ_a / g (α_z is about the horizontal z2 axis, docs/conventions.md);
    // the azimuth error is dominated by the east drift over Ω cos(φ+μ).
    const Site site = s.site();
    EXPECT_NEAR(p.std_dispersion[kErrAlphaZ] / (1e-3 / site.g_mps2), 1.0, 0.05);
    const double east_only = units::degph_to_radps(0.1) / site.omega_north();
    EXPECT_NEAR(p.std_dispersion[kErrAlphaY] / east_only, 1.0, 0.1);
}

TEST(MonteCarlo, PredictionMatchesALargeSampleOfTheAnalyticSolution) {
    // The prediction (Jacobian plus the second-order term) against 20 000 draws of the static
    // model and the analytic solution (no time-domain run: microseconds each), the same spreads
    // plus α(0) and scale-error spreads. Bound: 4 standard errors of the sample std with the
    // sample kurtosis (2.0 % for a normal error) and 4 standard errors of the mean.
    Scenario s = seed_case();
    s.dispersion.accel_bias_sigma_mps2 = Vec3::Constant(1e-3);
    s.dispersion.gyro_drift_sigma_radps = Vec3::Constant(units::degph_to_radps(0.1));
    s.dispersion.accel_scale_sigma = Vec3::Constant(1e-4);
    s.dispersion.gyro_scale_sigma = Vec3::Constant(1e-4);
    s.dispersion.alpha0_sigma_rad = Vec3::Constant(units::arcmin_to_rad(30.0));
    const McPrediction p = predict_monte_carlo(s);
    const Site site = s.site();
    const long n = 20000;
    std::vector<McRun> runs(static_cast<std::size_t>(n));
    for (long k = 0; k < n; ++k) {
        Rng rng(run_stream_seed(99, static_cast<std::uint64_t>(k)));
        const Scenario d = apply_dispersion(s, sample_dispersion(s, rng), 99, k);
        const StaticTruth t = static_truth(site, d.alpha0_rad, d.accel, d.gyro);
        const AnalyticSolution a = analytic_alignment(site, t.a_1c, t.omega_1c);
        runs[static_cast<std::size_t>(k)].analytic = analytic_errors(a, t, d.alpha0_rad);
    }
    const McStats st = error_statistics(runs, true);
    for (int i = 0; i < kMcErrorCount; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double kap = kurtosis(runs, i, true);
        const double bound = 4.0 * std_rel_error(n, std::max(3.0, kap));
        std::printf(
            "  %-15s std sample/predicted %.4f (linear only %.4f), kurtosis %.2f, bound %.1f %%\n",
            io::kMcErrorNames[i], st[k].std / p.std_total[i],
            st[k].std / p.std_dispersion_linear[i], kap, 100.0 * bound);
        EXPECT_NEAR(st[k].std / p.std_total[i], 1.0, bound) << io::kMcErrorNames[i];
        EXPECT_NEAR(st[k].mean, p.mean[i], 4.0 * p.std_total[i] / std::sqrt(n))
            << io::kMcErrorNames[i];
    }
}

TEST(MonteCarlo, NoiseEquivalentTimesAgreeWithTheClosedForms) {
    // With the prefilters and the χ filter opened up (edges far above the loops), the numerical
    // T_eff of each loop path equals the closed form T_w² / (T_w + 2∫(1 − h_step)²):
    // T_w² / (T_w + 1/(2ζω)) for the second-order loops, T_w² / (T_w + 2/(3ω)) for leveling.
    Scenario s = seed_case();
    s.filters.t.edge_hz = 2.0;
    s.filters.chi.edge_hz = 2.0;
    s.filters.t1.edge_hz = 50.0;
    const NoiseChainModel wide(s);
    const double tw = 150.0;
    ASSERT_DOUBLE_EQ(wide.window_s(), tw);
    const ObserverDesign& d = s.observer;
    const double az = tw * tw / (tw + 1.0 / (2.0 * d.azimuth_damping * d.azimuth_bandwidth_radps));
    const double lev = tw * tw / (tw + 2.0 / (3.0 * d.leveling_bandwidth_radps));
    EXPECT_NEAR(wide.loop_only_time_s(NoisePath::azimuth), az, 1e-9);
    EXPECT_NEAR(wide.loop_only_time_s(NoisePath::level), lev, 1e-9);
    for (NoisePath p :
         {NoisePath::level, NoisePath::vertical, NoisePath::azimuth, NoisePath::drift}) {
        const double numeric = wide.noise_equivalent_time_s(p);
        const double closed = wide.loop_only_time_s(p);
        std::printf("  %-9s T_eff numeric %.3f s, closed form %.3f s\n", noise_path_name(p),
                    numeric, closed);
        EXPECT_NEAR(numeric / closed, 1.0, 0.005) << noise_path_name(p);
    }
    // The seed's design: the T filter and the χ filter shorten T_eff by a few per cent.
    const NoiseChainModel seed(seed_case());
    const double t_az = seed.noise_equivalent_time_s(NoisePath::azimuth);
    EXPECT_GT(t_az, 0.9 * az);
    EXPECT_LT(t_az, az);
    // Gauss-Markov limits: a constant bias passes whole; a fast one is white noise of PSD 2σ²τ.
    EXPECT_NEAR(seed.gauss_markov_fraction(NoisePath::azimuth, 1e9), 1.0, 1e-5);
    const double tau = 0.05;
    EXPECT_NEAR(seed.gauss_markov_fraction(NoisePath::azimuth, tau) / (2.0 * tau / t_az), 1.0,
                0.01);
}

TEST(MonteCarlo, AzimuthAndDriftLoopResponsesAreTheImplementedOnes) {
    // The chain model's loops against the observer code itself: a sinusoidal east (north) rate
    // error of frequency f fed to AzimuthObserver; the azimuth (north drift estimate) settles to
    // Re(H(f) e^{j2πft}) × the input (over Ω cos(φ+μ) for the azimuth). At f = 0.005 Hz, just
    // below ω_A/2π, the implemented (K_α̇ s + K_α)/(s² + K_α̇ s + K_α) peaks at |H| = 1.245 while
    // a plain ω²/(s² + 2ζω s + ω²) would give 0.930, so this tells the two apart; the tolerance
    // covers the Euler steps at T (ωT = 0.0025).
    const Scenario s = seed_case();
    const Site site = s.site();
    const ObserverGains k = design_observer_gains(s.observer, site.g_mps2);
    const NoiseChainModel model(s);
    const double f = 0.005, t = s.timing.step_period_s, w = 2.0 * std::numbers::pi * f;
    const double amp = 1e-8;  // rad/s: 0.002 °/h, a linear-range azimuth swing of 0.3′
    const double alpha_y = s.alpha0_rad.y();
    for (int channel : {2, 0}) {  // 2: east (azimuth), 0: north (drift estimate)
        AzimuthObserver obs;
        obs.start(turn_y(alpha_y), Eigen::Vector2d::Zero());
        const long steps = static_cast<long>(std::lround(3000.0 / t));
        const long from = steps - static_cast<long>(std::lround(1000.0 / t));  // 5 whole periods
        double c_sum = 0.0, s_sum = 0.0;
        for (long n = 1; n <= steps; ++n) {
            const double tn = static_cast<double>(n) * t;
            Vec3 omega_3 = site.omega_3;
            omega_3[channel] += amp * std::sin(w * tn);
            // the body is frame 2 (P = identity): Ω_2 = S̃_N ∘ Ω_4 ∘ S_N, Ω_4 = Ỹ(α_y) ∘ Ω_3 ∘
            // Y(α_y)
            const Vec3 omega_2 = to_turned(site.q_3_0, to_turned(turn_y(alpha_y), omega_3));
            obs.step(site, omega_2, Quat::Identity(), k, t);
            if (n > from) {
                const double out = channel == 2
                                       ? wrap_pi(obs.azimuth() - alpha_y) * site.omega_north()
                                       : obs.eps5().x();
                // the estimate after step n answers the input of step n: project on sin, cos
                s_sum += out * std::sin(w * tn);
                c_sum += out * std::cos(w * tn);
            }
        }
        const double m = static_cast<double>(steps - from);
        const std::complex<double> measured(2.0 * s_sum / m / amp, 2.0 * c_sum / m / amp);
        const std::complex<double> h =
            model.loop_response(channel == 2 ? NoisePath::azimuth : NoisePath::drift, f);
        std::printf("  %s loop at %.3f Hz: observer %.4f at %.4f rad, model %.4f at %.4f rad\n",
                    channel == 2 ? "azimuth" : "drift", f, std::abs(measured), std::arg(measured),
                    std::abs(h), std::arg(h));
        EXPECT_NEAR(std::abs(measured) / std::abs(h), 1.0, 0.01);
        EXPECT_NEAR(std::arg(measured), std::arg(h), 0.02);
    }
    EXPECT_NEAR(std::abs(model.loop_response(NoisePath::azimuth, f)), 1.245, 0.002);
}

TEST(MonteCarlo, AzimuthSpreadUnderWhiteGyroNoiseIsArwOverOmegaHorizontalRootTeff) {
    // Done-when of issue 6: white gyro noise alone (ARW N on each axis, no dispersion). The
    // azimuth estimate is the east rate error over Ω cos(φ+μ) through the chain T filter ×
    // azimuth loop × χ filter × running mean, so σ(α̂_y) = N / (Ω cos(φ+μ) √T_eff)
    // (docs/montecarlo.md). The drift estimates see the north and vertical rate errors through
    // the drift loop: σ(ε̂_x3) = σ(ε̂_y3) = N / √T_eff,drift. The leveling loop never sees a gyro,
    // so the tilts and Δâ_y0 do not vary at all. Bound: 20 % = 4 × 5.0 % (n = 200).
    Scenario s = seed_case();
    const double arw_deg_rth = 0.003;
    s.random.gyro_arw_radprs = units::deg_rth_to_rad_rts(arw_deg_rth);
    CampaignOptions o;
    o.runs = 200;
    o.seed = 4242;
    o.threads = 2;
    const Campaign c = run_campaign(s, o);
    const NoiseChainModel model(s);
    const double t_az = model.noise_equivalent_time_s(NoisePath::azimuth);
    const double t_drift = model.noise_equivalent_time_s(NoisePath::drift);
    const double n = s.random.gyro_arw_radprs;
    const double sigma_az = n / (s.site().omega_north() * std::sqrt(t_az));
    const double sigma_eps = n / std::sqrt(t_drift);
    const double bound = 4.0 * std_rel_error(o.runs);
    const double got_az = c.filter_stats[kErrAlphaY].std;
    std::printf(
        "  ARW %.4g deg/sqrt(h), T_eff %.2f s: sigma(alpha_y) sample %.4f', predicted %.4f' "
        "(ratio %.3f)\n",
        arw_deg_rth, t_az, units::rad_to_arcmin(got_az), units::rad_to_arcmin(sigma_az),
        got_az / sigma_az);
    EXPECT_NEAR(got_az / sigma_az, 1.0, bound);
    // The prediction's Jacobian has 1/|Ω_8 horizontal| (the measured horizontal rate, which
    // includes the nominal north drift) where the formula has Ω cos(φ+μ): 0.8 % apart here.
    EXPECT_NEAR(c.prediction.std_total[kErrAlphaY] / sigma_az, 1.0, 0.01);
    for (int i : {kErrEps3X, kErrEps3Y}) {
        const double got = c.filter_stats[static_cast<std::size_t>(i)].std;
        std::printf("  %s: sample %.5g deg/h, predicted %.5g deg/h (ratio %.3f)\n",
                    io::kMcErrorNames[i], units::radps_to_degph(got),
                    units::radps_to_degph(sigma_eps), got / sigma_eps);
        EXPECT_NEAR(got / sigma_eps, 1.0, bound);
    }
    for (int i : {kErrAlphaX, kErrAlphaZ, kErrDeltaAy0})
        EXPECT_EQ(c.filter_stats[static_cast<std::size_t>(i)].std, 0.0) << io::kMcErrorNames[i];
    // the analytic solution sees no noise at all
    EXPECT_LT(c.analytic_stats[kErrAlphaY].std, 1e-14);
}

TEST(MonteCarlo, ThreadCountNeverChangesANumberAndRunsAreIndependent) {
    Scenario s = seed_case();
    s.dispersion.accel_bias_sigma_mps2 = Vec3::Constant(1e-3);
    s.dispersion.gyro_drift_sigma_radps = Vec3::Constant(units::degph_to_radps(0.1));
    s.dispersion.phase_uniform = true;
    s.random.accel_vrw_mpsprs = units::mps_rth_to_mps_rts(0.02);
    CampaignOptions o;
    o.runs = 5;
    o.seed = 77;
    o.threads = 1;
    const Campaign c1 = run_campaign(s, o);
    o.threads = 2;
    const Campaign c2 = run_campaign(s, o);
    EXPECT_EQ(io::montecarlo_json(s, c1).dump(), io::montecarlo_json(s, c2).dump());
    std::ostringstream csv1, csv2;
    io::write_montecarlo_csv(csv1, c1);
    io::write_montecarlo_csv(csv2, c2);
    EXPECT_EQ(csv1.str(), csv2.str());
    for (long k = 0; k < o.runs; ++k) {
        EXPECT_TRUE(same_bits(c1.results[static_cast<std::size_t>(k)],
                              c2.results[static_cast<std::size_t>(k)]));
        // run k is a function of (S, k) alone
        EXPECT_TRUE(
            same_bits(c1.results[static_cast<std::size_t>(k)], run_monte_carlo_one(s, o.seed, k)));
    }
    // every run differs from the first, in what it drew and in its errors
    for (long k = 1; k < o.runs; ++k) {
        const McRun& r = c1.results[static_cast<std::size_t>(k)];
        EXPECT_NE(r.stream_seed, c1.results[0].stream_seed);
        EXPECT_FALSE(r.values.accel_bias_mps2 == c1.results[0].values.accel_bias_mps2);
        EXPECT_FALSE(r.values.phase_rad == c1.results[0].values.phase_rad);
        EXPECT_TRUE((r.filter != c1.results[0].filter).all());
    }
    // another campaign seed gives other runs
    const McRun other = run_monte_carlo_one(s, o.seed + 1, 0);
    EXPECT_TRUE((other.filter != c1.results[0].filter).all());
}

TEST(MonteCarlo, NoDispersionNoNoiseRepeatsTheSeedRunExactly) {
    // All spreads zero and no random errors: every run is the seed's deterministic alignment.
    const Scenario s = seed_case();
    CampaignOptions o;
    o.runs = 2;
    o.threads = 2;
    const Campaign c = run_campaign(s, o);
    const AlignmentRun ref = simulate_alignment(s);
    const McErrors e = filter_errors(ref.filter, ref.truth, s.alpha0_rad);
    for (const McRun& r : c.results) EXPECT_TRUE((r.filter == e).all());
    EXPECT_EQ(c.filter_stats[kErrAlphaY].std, 0.0);
    // the nominal analytic error is the seed's methodical error with the opposite sign (20), (26)
    EXPECT_NEAR(c.prediction.nominal_error[kErrAlphaY], -ref.method.alpha_actual_rad.y(), 1e-15);
    EXPECT_TRUE((c.prediction.std_total == 0.0).all());
}

TEST(MonteCarlo, OptionsProgressAndErrors) {
    const Scenario s = seed_case();
    CampaignOptions o;
    o.runs = 0;
    EXPECT_THROW(run_campaign(s, o), std::invalid_argument);
    o.runs = 3;
    o.threads = -1;
    EXPECT_THROW(run_campaign(s, o), std::invalid_argument);
    o.threads = 2;
    long last = -1, calls = 0;
    bool monotone = true;
    run_campaign(s, o, [&](long done, long total) {
        EXPECT_EQ(total, 3);
        monotone = monotone && done >= last;
        last = done;
        ++calls;
    });
    EXPECT_TRUE(monotone);
    EXPECT_EQ(last, 3);
    EXPECT_GE(calls, 1);
    // an exception inside a run (here the noise source's: a Gauss-Markov bias without a
    // correlation time) stops the campaign and comes out of run_campaign
    Scenario bad = s;
    bad.random.gyro_bias_instability_radps = 1e-7;
    bad.random.gyro_bias_correlation_s = 0.0;
    EXPECT_THROW(run_campaign(bad, o), std::invalid_argument);
}

TEST(MonteCarlo, ReportsHaveTheDocumentedShape) {
    Scenario s = seed_case();
    s.dispersion.accel_bias_sigma_mps2 = Vec3::Constant(1e-3);
    CampaignOptions o;
    o.runs = 3;
    o.seed = 9;
    o.threads = 2;
    const Campaign c = run_campaign(s, o);
    const auto j = io::montecarlo_json(s, c);
    EXPECT_EQ(j["runs"], 3);
    EXPECT_EQ(j["seed"], 9u);
    for (const char* name : io::kMcErrorNames) {
        for (const char* section : {"errors", "analytic_errors"})
            for (const char* stat : {"mean", "std", "rms", "max_abs"})
                EXPECT_TRUE(j[section][name][stat].is_number())
                    << section << '.' << name << '.' << stat;
        EXPECT_TRUE(j["predicted_std"][name].is_number()) << name;
    }
    EXPECT_NEAR(j["errors"]["alpha_y_arcmin"]["mean"].get<double>(),
                units::rad_to_arcmin(c.filter_stats[kErrAlphaY].mean), 1e-12);
    EXPECT_TRUE(j["noise_equivalent_time_s"]["azimuth"].is_number());
    std::ostringstream csv;
    io::write_montecarlo_csv(csv, c);
    std::istringstream in(csv.str());
    std::string line;
    int lines = 0;
    std::size_t columns = 0;
    while (std::getline(in, line)) {
        const std::size_t n =
            static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
        if (lines == 0) {
            columns = n;
            EXPECT_EQ(line.rfind("index,stream_seed,accel_bias_x_mps2", 0), 0u);
        } else {
            EXPECT_EQ(n, columns);
        }
        ++lines;
    }
    EXPECT_EQ(lines, 4);
    EXPECT_EQ(columns, 2u + 18u + 12u);
}

TEST(MonteCarloCli, SameSeedSameJsonWithOneOrTwoThreadsAndBadInputExits2) {
    const std::string cli = SINSALIGN_CLI;
    const std::string scen = kSrc + "/scenarios/seed_montecarlo.toml";
    const std::string dir = ::testing::TempDir();
    const std::string j1 = dir + "/mc_t1.json", j2 = dir + "/mc_t2.json",
                      csv = dir + "/mc_runs.csv";
    std::remove(j1.c_str());
    std::remove(j2.c_str());
    const auto run = [&](const std::string& args) {
        const std::string cmd = "'" + cli + "' montecarlo " + args + " >/dev/null 2>&1";
        const int rc = std::system(cmd.c_str());
        return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    };
    ASSERT_EQ(
        run("'" + scen + "' --runs 4 --seed 3 --threads 1 --json '" + j1 + "' --csv '" + csv + "'"),
        0);
    ASSERT_EQ(run("'" + scen + "' --runs 4 --seed 3 --threads 2 --json '" + j2 + "'"), 0);
    const std::string a = read_file(j1), b = read_file(j2);
    EXPECT_FALSE(a.empty());
    EXPECT_EQ(a, b);
    EXPECT_NE(a.find("\"predicted_std\""), std::string::npos);
    const std::string rows = read_file(csv);
    EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 5);
    const std::string bad = dir + "/mc_bad.json";
    std::remove(bad.c_str());
    EXPECT_EQ(run("'" + scen + "' --runs 2 --seed -1 --json '" + bad + "'"), 2);
    EXPECT_EQ(run("'" + scen + "' --runs 0 --seed 1 --json '" + bad + "'"), 2);
    EXPECT_EQ(run("'" + kSrc + "/scenarios/nosuch.toml' --runs 2 --seed 1 --json '" + bad + "'"),
              2);
    EXPECT_FALSE(std::ifstream(bad).good());
}
