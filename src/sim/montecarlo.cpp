#include "sinsalign/sim/montecarlo.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "sinsalign/estimator/information_bound.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/estimator/observers.hpp"

namespace sinsalign {

// ---------------------------------------------------------------------------------------------
// Errors of one run

McErrors estimate_errors(const Vec3& alpha, const Vec3& eps3, double delta_ay0,
                         const StaticTruth& t, const Vec3& alpha0) {
    McErrors e;
    e[kErrAlphaX] = alpha.x() - alpha0.x();
    e[kErrAlphaY] = wrap_pi(alpha.y() - alpha0.y());
    e[kErrAlphaZ] = alpha.z() - alpha0.z();
    e[kErrEps3X] = eps3.x() - t.eps3_sigma.x();
    e[kErrEps3Y] = eps3.y() - t.eps3_sigma.y();
    e[kErrDeltaAy0] = delta_ay0 - t.delta_a0_sigma.y();
    return e;
}

McErrors filter_errors(const AlignmentEstimate& f, const StaticTruth& t, const Vec3& alpha0) {
    return estimate_errors(f.alpha_rad, f.eps3_radps, f.delta_ay0_mps2, t, alpha0);
}

McErrors analytic_errors(const AnalyticSolution& a, const StaticTruth& t, const Vec3& alpha0) {
    return estimate_errors(a.beta_rad, a.eps3_radps, a.delta_ay0_mps2, t, alpha0);
}

McRun run_monte_carlo_one(const Scenario& nominal, std::uint64_t campaign_seed, long index,
                          const RunOptions& options) {
    McRun r;
    r.index = index;
    r.stream_seed = run_stream_seed(campaign_seed, static_cast<std::uint64_t>(index));
    Rng rng(r.stream_seed);
    r.values = sample_dispersion(nominal, rng);  // first the dispersed values, ...
    const Scenario s = apply_dispersion(nominal, r.values, campaign_seed, index);
    // ... then the sensor noise, from the same stream (simulation.hpp: noise_stream)
    RunOptions o = options;
    o.seed = campaign_seed;
    o.run_index = index;
    const AlignmentRun run = simulate_alignment(s, o);
    // errors of the reported estimate against the truth of the same instant
    const bool at_end = run.filter.hand_over.estimate_instant == AttitudeInstant::last_sample;
    r.filter = filter_errors(run.filter, run.truth,
                             at_end ? body_angles(run.truth_hand_over_q_0_1) : s.alpha0_rad);
    r.analytic = analytic_errors(run.analytic, run.truth, s.alpha0_rad);
    return r;
}

ErrorStats sample_statistics(const std::vector<double>& v) {
    ErrorStats e;
    if (v.empty()) return e;
    const double n = static_cast<double>(v.size());
    // two passes in index order, shifted by the first value (a constant sample then has a mean
    // equal to it and a spread of exactly zero)
    const double shift = v.front();
    double sum = 0.0, sum_sq = 0.0, max_abs = 0.0;
    for (double x : v) {
        sum += x - shift;
        sum_sq += x * x;
        max_abs = std::max(max_abs, std::fabs(x));
    }
    const double mean_shifted = sum / n;
    double dev_sq = 0.0;
    for (double x : v) {
        const double d = (x - shift) - mean_shifted;
        dev_sq += d * d;
    }
    e.mean = shift + mean_shifted;
    e.std = v.size() > 1 ? std::sqrt(dev_sq / (n - 1.0)) : 0.0;
    e.rms = std::sqrt(sum_sq / n);
    e.max_abs = max_abs;
    return e;
}

McStats error_statistics(const std::vector<McRun>& runs, bool analytic) {
    McStats st{};
    std::vector<double> v(runs.size());
    for (int i = 0; i < kMcErrorCount; ++i) {
        for (std::size_t k = 0; k < runs.size(); ++k)
            v[k] = analytic ? runs[k].analytic[i] : runs[k].filter[i];
        st[static_cast<std::size_t>(i)] = sample_statistics(v);
    }
    return st;
}

// ---------------------------------------------------------------------------------------------
// The linearized prediction

namespace {

/// The 15 dispersed parameters as one vector: Δa_1, ε_1, δK_m^W, δK_m^φ, α(0).
using Params = Eigen::Matrix<double, 15, 1>;

Params params_of(const Scenario& s) {
    Params p;
    p << s.accel.bias, s.gyro.bias, s.accel.scale_error, s.gyro.scale_error, s.alpha0_rad;
    return p;
}

McErrors analytic_error_at(const Scenario& s, const Site& site, const Params& p) {
    TriadErrors accel = s.accel, gyro = s.gyro;
    accel.bias = p.segment<3>(0);
    gyro.bias = p.segment<3>(3);
    accel.scale_error = p.segment<3>(6);
    gyro.scale_error = p.segment<3>(9);
    const Vec3 alpha0 = p.segment<3>(12);
    const StaticTruth t = static_truth(site, alpha0, accel, gyro);
    const AnalyticSolution a = analytic_alignment(site, t.a_1c, t.omega_1c);
    return analytic_errors(a, t, alpha0);
}

}  // namespace

const char* prediction_source_name(McPredictionSource s) noexcept {
    switch (s) {
        case McPredictionSource::chain_model:
            return "chain model";
        case McPredictionSource::covariance:
            return "method covariance";
        case McPredictionSource::none:
            return "none";
    }
    return "none";
}

McPrediction predict_monte_carlo(const Scenario& nominal, const std::string& method,
                                 std::uint64_t seed) {
    if (method == "luenberger") return predict_monte_carlo(nominal);
    McPrediction p = predict_monte_carlo(nominal);
    p.method = method;
    RunOptions o;
    o.method = method;
    o.seed = seed;
    const AlignmentRun run = simulate_alignment(nominal, o);
    if (!run.filter.has_covariance) {
        p = McPrediction{};
        p.method = method;
        p.source = McPredictionSource::none;
        return p;
    }
    p.source = McPredictionSource::covariance;
    for (int i = 0; i < kMcErrorCount; ++i)
        p.std_random[i] = std::sqrt(run.filter.covariance(i, i));
    p.std_total = (p.std_dispersion.square() + p.std_random.square()).sqrt();
    p.t_eff_s.fill(0.0);
    p.t_loop_only_s.fill(0.0);
    return p;
}

McPrediction predict_monte_carlo(const Scenario& s) {
    McPrediction pr;
    const Site site = s.site();
    const Params p0 = params_of(s);
    pr.nominal_error = analytic_error_at(s, site, p0);

    // Dispersion: central differences, steps small against any spread worth simulating and
    // large against rounding (the errors are smooth in every parameter).
    const double kStep[5] = {1e-6, 1e-11, 1e-7, 1e-7, 1e-7};  // m/s², rad/s, 1, 1, rad
    Params sigma;
    sigma << s.dispersion.accel_bias_sigma_mps2, s.dispersion.gyro_drift_sigma_radps,
        s.dispersion.accel_scale_sigma, s.dispersion.gyro_scale_sigma,
        s.dispersion.alpha0_sigma_rad;
    McErrors var_d = McErrors::Zero();
    for (int j = 0; j < 15; ++j) {
        const double h = kStep[j / 3];
        Params up = p0, down = p0;
        up[j] += h;
        down[j] -= h;
        const McErrors d =
            (analytic_error_at(s, site, up) - analytic_error_at(s, site, down)) / (2.0 * h);
        pr.jacobian_dispersion.col(j) = d.matrix();
        var_d += (d * sigma[j]).square();
    }
    pr.std_dispersion_linear = var_d.sqrt();
    // Second order: for e = e0 + J p + ½ pᵀ H p with p ~ N(0, Σ), Σ diagonal,
    //   E e = e0 + ½ Σ_j H_jj σ_j²,   Var e = Σ_j (J_j σ_j)² + ½ Σ_jk (H_jk σ_j σ_k)².
    // It matters where the first order nearly vanishes: Δâ_y0 − Δa_y0^Σ = |a| − g − Δa_y0 is
    // quadratic in the horizontal accelerometer error, (Δa_h)²/(2g). H by central differences
    // with steps of σ/10 over the dispersed parameters only.
    std::vector<int> active;
    for (int j = 0; j < 15; ++j)
        if (sigma[j] > 0.0) active.push_back(j);
    const McErrors e0 = pr.nominal_error;
    McErrors mean_shift = McErrors::Zero();
    const auto at = [&](int j, double dj, int k, double dk) {
        Params q = p0;
        q[j] += dj;
        q[k] += dk;
        return analytic_error_at(s, site, q);
    };
    for (std::size_t a = 0; a < active.size(); ++a) {
        const int j = active[a];
        const double hj = 0.1 * sigma[j];
        const McErrors hjj = (at(j, hj, j, 0.0) - 2.0 * e0 + at(j, -hj, j, 0.0)) / (hj * hj);
        mean_shift += 0.5 * hjj * sigma[j] * sigma[j];
        var_d += 0.5 * (hjj * sigma[j] * sigma[j]).square();
        for (std::size_t b = a + 1; b < active.size(); ++b) {
            const int k = active[b];
            const double hk = 0.1 * sigma[k];
            const McErrors hjk =
                (at(j, hj, k, hk) - at(j, hj, k, -hk) - at(j, -hj, k, hk) + at(j, -hj, k, -hk)) /
                (4.0 * hj * hk);
            var_d += 2.0 * 0.5 * (hjk * sigma[j] * sigma[k]).square();  // H_jk and H_kj
        }
    }
    pr.mean = e0 + mean_shift;
    pr.std_dispersion = var_d.sqrt();

    // Random errors: DC gains from the readings, shapes from the chain model.
    const StaticTruth t = static_truth(site, s.alpha0_rad, s.accel, s.gyro);
    // (the Jacobian of the analytic solution, information_bound.hpp: McErrors has its order)
    Array6 readings;
    readings << t.omega_1c.array(), t.a_1c.array();
    pr.jacobian_reading = analytic_jacobian(site, readings);
    const NoiseChainModel model(s);
    pr.window_s = model.window_s();
    for (int k = 0; k < kNoisePathCount; ++k) {
        pr.t_eff_s[static_cast<std::size_t>(k)] =
            model.noise_equivalent_time_s(static_cast<NoisePath>(k));
        pr.t_loop_only_s[static_cast<std::size_t>(k)] =
            model.loop_only_time_s(static_cast<NoisePath>(k));
    }
    const RandomErrors& r = s.random;
    ReadingNoise noise;
    for (std::size_t j = 0; j < 3; ++j) {
        noise[j] = {r.gyro_arw_radprs, r.gyro_bias_instability_radps, r.gyro_bias_correlation_s};
        noise[3 + j] = {r.accel_vrw_mpsprs, r.accel_bias_instability_mps2,
                        r.accel_bias_correlation_s};
    }
    const McErrors var_r =
        observer_noise_covariance(model, pr.jacobian_reading, noise).diagonal().array();
    pr.std_random = var_r.sqrt();
    pr.std_total = (var_d + var_r).sqrt();
    return pr;
}

// ---------------------------------------------------------------------------------------------
// The campaign

Campaign run_campaign(const Scenario& nominal, const CampaignOptions& o,
                      const ProgressCallback& progress) {
    if (o.runs < 1 || o.runs > kMaxCampaignRuns)
        throw std::invalid_argument("montecarlo: runs = " + std::to_string(o.runs) +
                                    ": must be in [1, 10000000]");
    if (o.threads < 0 || o.threads > 1024)
        throw std::invalid_argument("montecarlo: threads = " + std::to_string(o.threads) +
                                    ": must be in [0, 1024] (0 = all cores)");
    if (o.batch < 0 || o.batch > kMcBatchLanes)
        throw std::invalid_argument("montecarlo: batch = " + std::to_string(o.batch) +
                                    ": must be in [0, " + std::to_string(kMcBatchLanes) + "]");
    std::vector<long> indices = o.indices;
    if (indices.empty()) {
        indices.resize(static_cast<std::size_t>(o.runs));
        for (long i = 0; i < o.runs; ++i) indices[static_cast<std::size_t>(i)] = i;
    } else {
        for (std::size_t k = 0; k < indices.size(); ++k)
            if (indices[k] < 0 || indices[k] >= o.runs || (k > 0 && indices[k] <= indices[k - 1]))
                throw std::invalid_argument(
                    "montecarlo: run indices must increase within [0, runs)");
    }
    const long total = static_cast<long>(indices.size());
    const long batch = o.batch == 0 ? kMcBatchLanes : o.batch;
    const long batches = (total + batch - 1) / batch;
    Campaign c;
    c.runs = total;
    c.requested_runs = total;
    c.seed = o.seed;
    c.method = o.method;
    c.errors_instant = make_method(o.method, nominal.config(), nominal.site())->attitude_instant();
    if (o.predict) c.prediction = predict_monte_carlo(nominal, o.method, o.seed);
    int threads = o.threads;
    if (threads == 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
    threads = static_cast<int>(std::max<long>(1, std::min<long>(threads, batches)));
    c.threads = threads;
    c.results.resize(static_cast<std::size_t>(total));
    std::vector<char> finished(static_cast<std::size_t>(total), 0);
    RunOptions run_opts;
    run_opts.method = o.method;

    std::atomic<long> next{0};
    std::atomic<long> done{0};
    std::atomic<bool> stop{false};
    std::atomic<bool> stopped_by_request{false};
    std::exception_ptr error;
    std::mutex mutex;
    std::condition_variable cv;
    const auto worker = [&]() {
        for (;;) {
            if (stop.load(std::memory_order_relaxed)) break;
            if (o.stop && o.stop()) {
                stopped_by_request.store(true);
                stop.store(true);
                break;
            }
            const long b = next.fetch_add(1, std::memory_order_relaxed);
            if (b >= batches) break;
            const long from = b * batch, to = std::min(total, from + batch);
            try {
                if (batch == 1) {
                    c.results[static_cast<std::size_t>(from)] = run_monte_carlo_one(
                        nominal, o.seed, indices[static_cast<std::size_t>(from)], run_opts);
                } else {
                    const std::vector<long> part(indices.begin() + from, indices.begin() + to);
                    std::vector<McRun> r = run_monte_carlo_batch(nominal, o.seed, part, run_opts);
                    for (long k = from; k < to; ++k)
                        c.results[static_cast<std::size_t>(k)] =
                            std::move(r[static_cast<std::size_t>(k - from)]);
                }
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex);
                if (!error) error = std::current_exception();
                stop.store(true);
            }
            {
                std::lock_guard<std::mutex> lock(mutex);
                for (long k = from; k < to; ++k) finished[static_cast<std::size_t>(k)] = 1;
                done.fetch_add(to - from, std::memory_order_release);
            }
            cv.notify_one();
        }
        std::lock_guard<std::mutex> lock(mutex);  // wake the waiting thread once this one is done
        cv.notify_one();
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads));
    try {
        for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    } catch (...) {
        stop.store(true);
        for (auto& th : pool) th.join();
        throw;
    }
    std::exception_ptr progress_error;
    {
        std::unique_lock<std::mutex> lock(mutex);
        const auto all_done = [&] {
            return done.load(std::memory_order_acquire) >= total || stop.load();
        };
        long reported = -1;
        while (!all_done()) {
            cv.wait_for(lock, std::chrono::milliseconds(200), all_done);
            const long d = done.load(std::memory_order_acquire);
            if (!progress || d == reported || d >= total) continue;
            lock.unlock();
            try {
                progress(d, total);
            } catch (...) {
                progress_error = std::current_exception();
                stop.store(true);
            }
            lock.lock();
            reported = d;
        }
    }
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
    if (progress_error) std::rethrow_exception(progress_error);
    if (stopped_by_request.load()) {
        // the longest prefix of finished runs: a run in the middle is dropped, never half-counted
        long k = 0;
        while (k < total && finished[static_cast<std::size_t>(k)] != 0) ++k;
        if (k < total) {
            c.partial = true;
            c.runs = k;
            c.results.resize(static_cast<std::size_t>(k));
        }
    }
    if (progress) progress(c.runs, total);
    c.filter_stats = error_statistics(c.results, false);
    c.analytic_stats = error_statistics(c.results, true);
    return c;
}

}  // namespace sinsalign
