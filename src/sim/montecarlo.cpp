#include "sinsalign/sim/montecarlo.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <complex>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <mutex>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "sinsalign/estimator/information_bound.hpp"
#include "sinsalign/estimator/methods/i0.hpp"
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
    r.has_covariance = run.filter.has_covariance;
    r.covariance = run.filter.covariance;
    return r;
}

namespace {

/// The end of sample_statistics' arithmetic, shared with SampleColumns so that both give the
/// same bits: the mean from the shifted sum, the spread from the deviations' squares.
double shifted_mean(double sum, long count) { return sum / static_cast<double>(count); }

ErrorStats finish_statistics(double shift, double mean_shifted, double sum_sq, double max_abs,
                             double dev_sq, long count) {
    const double n = static_cast<double>(count);
    ErrorStats e;
    e.mean = shift + mean_shifted;
    e.std = count > 1 ? std::sqrt(dev_sq / (n - 1.0)) : 0.0;
    e.rms = std::sqrt(sum_sq / n);
    e.max_abs = max_abs;
    return e;
}

}  // namespace

ErrorStats sample_statistics(const std::vector<double>& v) {
    if (v.empty()) return {};
    // two passes in index order, shifted by the first value (a constant sample then has a mean
    // equal to it and a spread of exactly zero)
    const double shift = v.front();
    double sum = 0.0, sum_sq = 0.0, max_abs = 0.0;
    for (double x : v) {
        sum += x - shift;
        sum_sq += x * x;
        max_abs = std::max(max_abs, std::fabs(x));
    }
    const long count = static_cast<long>(v.size());
    const double mean_shifted = shifted_mean(sum, count);
    double dev_sq = 0.0;
    for (double x : v) {
        const double d = (x - shift) - mean_shifted;
        dev_sq += d * d;
    }
    return finish_statistics(shift, mean_shifted, sum_sq, max_abs, dev_sq, count);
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
// Statistics without keeping the runs

SpillFile::SpillFile() : file_(std::tmpfile()) {
    if (file_ != nullptr) std::setvbuf(file_, nullptr, _IOFBF, std::size_t{1} << 16);
}

SpillFile::~SpillFile() {
    if (file_ != nullptr) std::fclose(file_);
}

void SpillFile::write(const void* data, std::size_t bytes) {
    if (bytes == 0) return;
    if (file_ == nullptr) {
        const char* p = static_cast<const char*>(data);
        memory_.insert(memory_.end(), p, p + bytes);
    } else if (std::fwrite(data, 1, bytes, file_) != bytes) {
        throw std::runtime_error(std::string("cannot write a temporary file (") +
                                 std::strerror(errno) + ")");
    }
    size_ += bytes;
}

void SpillFile::read_all(const std::function<void(const char*, std::size_t)>& chunk) {
    if (file_ == nullptr) {
        if (!memory_.empty()) chunk(memory_.data(), memory_.size());
        return;
    }
    if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0)
        throw std::runtime_error(std::string("cannot read a temporary file back (") +
                                 std::strerror(errno) + ")");
    std::vector<char> buf(std::size_t{1} << 16);
    std::uint64_t left = size_;
    while (left > 0) {
        const std::size_t want =
            static_cast<std::size_t>(std::min<std::uint64_t>(left, buf.size()));
        const std::size_t got = std::fread(buf.data(), 1, want, file_);
        if (got == 0) throw std::runtime_error("cannot read a temporary file back (it is shorter)");
        chunk(buf.data(), got);
        left -= got;
    }
    std::fseek(file_, 0, SEEK_END);  // further writes append
}

SampleColumns::SampleColumns(int columns, long rows_in_memory)
    : columns_(columns),
      rows_in_memory_(rows_in_memory),
      first_(static_cast<std::size_t>(columns)) {}

void SampleColumns::add(const double* row) {
    for (int i = 0; i < columns_; ++i) {  // sample_statistics' first pass, one value further
        FirstPass& f = first_[static_cast<std::size_t>(i)];
        const double x = row[i];
        if (rows_ == 0) f.shift = x;
        f.sum += x - f.shift;
        f.sum_sq += x * x;
        f.max_abs = std::max(f.max_abs, std::fabs(x));
    }
    if (rows_ < rows_in_memory_)
        memory_.insert(memory_.end(), row, row + columns_);
    else
        spill_.write(row, sizeof(double) * static_cast<std::size_t>(columns_));
    ++rows_;
}

std::vector<ErrorStats> SampleColumns::statistics() {
    const auto cols = static_cast<std::size_t>(columns_);
    std::vector<ErrorStats> out(cols);
    if (rows_ == 0) return out;
    std::vector<double> mean_shifted(cols), dev_sq(cols, 0.0);
    for (std::size_t i = 0; i < cols; ++i) mean_shifted[i] = shifted_mean(first_[i].sum, rows_);
    const auto second_pass = [&](const double* row) {
        for (std::size_t i = 0; i < cols; ++i) {
            const double d = (row[i] - first_[i].shift) - mean_shifted[i];
            dev_sq[i] += d * d;
        }
    };
    for (std::size_t at = 0; at < memory_.size(); at += cols) second_pass(memory_.data() + at);
    std::vector<char> carry;  // a row may straddle two chunks of the file
    const std::size_t row_bytes = sizeof(double) * cols;
    std::vector<double> row(cols);
    spill_.read_all([&](const char* data, std::size_t bytes) {
        carry.insert(carry.end(), data, data + bytes);
        std::size_t at = 0;
        for (; at + row_bytes <= carry.size(); at += row_bytes) {
            std::memcpy(row.data(), carry.data() + at, row_bytes);
            second_pass(row.data());
        }
        carry.erase(carry.begin(), carry.begin() + static_cast<std::ptrdiff_t>(at));
    });
    for (std::size_t i = 0; i < cols; ++i)
        out[i] = finish_statistics(first_[i].shift, mean_shifted[i], first_[i].sum_sq,
                                   first_[i].max_abs, dev_sq[i], rows_);
    return out;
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

/// The scenario's random-error keys as each channel's noise (the same on the three axes).
ReadingNoise reading_noise(const RandomErrors& r) {
    ReadingNoise noise;
    for (std::size_t j = 0; j < 3; ++j) {
        noise[j] = {r.gyro_arw_radprs, r.gyro_bias_instability_radps, r.gyro_bias_correlation_s};
        noise[3 + j] = {r.accel_vrw_mpsprs, r.accel_bias_instability_mps2,
                        r.accel_bias_correlation_s};
    }
    return noise;
}

/// i0's random part: its fit's noise model (i0_noise_covariance) about the true track, the body
/// at α(0), with the scenario's densities (docs/methods.md, "σ of every method").
McErrors i0_random_std(const Scenario& s) {
    const Site site = s.site();
    const double dt = kI0FitEvery * s.timing.sample_period_s;
    const long samples = std::lround(std::floor(s.timing.duration_s / dt + 1e-9));
    const Eigen::Matrix4d c = i0_noise_covariance(site, site.q_3_0 * body_turn(s.alpha0_rad), dt,
                                                  samples, reading_noise(s.random));
    return i0_alpha_covariance(site, s.alpha0_rad, c).diagonal().array().sqrt();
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
        case McPredictionSource::noise_model:
            return "method noise model";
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
    p.t_eff_s.fill(0.0);
    p.t_loop_only_s.fill(0.0);
    if (method == "i0") {  // the dispersion part as for the others, the random part its own
        p.source = McPredictionSource::noise_model;
        p.std_random = i0_random_std(nominal);
        p.std_total = (p.std_dispersion.square() + p.std_random.square()).sqrt();
        return p;
    }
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
    return p;
}

namespace {

/// The spreads of the 15 dispersed parameters, in the order of Params.
Params dispersion_sigma(const Scenario& s) {
    Params sigma;
    sigma << s.dispersion.accel_bias_sigma_mps2, s.dispersion.gyro_drift_sigma_radps,
        s.dispersion.accel_scale_sigma, s.dispersion.gyro_scale_sigma,
        s.dispersion.alpha0_sigma_rad;
    return sigma;
}

/// Dispersion, first order: the Jacobian by central differences, steps small against any
/// spread worth simulating and large against rounding (the errors are smooth in every
/// parameter). Returns Σ (J_j σ_j)².
McErrors dispersion_linear(const Scenario& s, const Site& site, const Params& p0,
                           const Params& sigma, McPrediction& pr) {
    const double kStep[5] = {1e-6, 1e-11, 1e-7, 1e-7, 1e-7};  // m/s², rad/s, 1, 1, rad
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
    return var_d;
}

/// Second order: for e = e0 + J p + ½ pᵀ H p with p ~ N(0, Σ), Σ diagonal,
///   E e = e0 + ½ Σ_j H_jj σ_j²,   Var e = Σ_j (J_j σ_j)² + ½ Σ_jk (H_jk σ_j σ_k)².
/// It matters where the first order nearly vanishes: Δâ_y0 − Δa_y0^Σ = |a| − g − Δa_y0 is
/// quadratic in the horizontal accelerometer error, (Δa_h)²/(2g). H by central differences
/// with steps of σ/10 over the dispersed parameters only. Adds to `var_d`, returns the mean's
/// shift.
McErrors dispersion_second_order(const Scenario& s, const Site& site, const Params& p0,
                                 const Params& sigma, const McErrors& e0, McErrors& var_d) {
    std::vector<int> active;
    for (int j = 0; j < 15; ++j)
        if (sigma[j] > 0.0) active.push_back(j);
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
    return mean_shift;
}

/// Random errors: DC gains from the readings, shapes from the chain model. Fills the reading
/// Jacobian, the window and the chain's times; returns the variances.
McErrors random_variance(const Scenario& s, const Site& site, McPrediction& pr) {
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
    return observer_noise_covariance(model, pr.jacobian_reading, reading_noise(s.random))
        .diagonal()
        .array();
}

}  // namespace

McPrediction predict_monte_carlo(const Scenario& s) {
    McPrediction pr;
    const Site site = s.site();
    const Params p0 = params_of(s);
    pr.nominal_error = analytic_error_at(s, site, p0);
    const Params sigma = dispersion_sigma(s);
    McErrors var_d = dispersion_linear(s, site, p0, sigma, pr);
    pr.std_dispersion_linear = var_d.sqrt();
    const McErrors e0 = pr.nominal_error;
    pr.mean = e0 + dispersion_second_order(s, site, p0, sigma, e0, var_d);
    pr.std_dispersion = var_d.sqrt();
    const McErrors var_r = random_variance(s, site, pr);
    pr.std_random = var_r.sqrt();
    pr.std_total = (var_d + var_r).sqrt();
    return pr;
}

// ---------------------------------------------------------------------------------------------
// The campaign

namespace {

/// Throws std::invalid_argument for options no campaign can have.
void check_campaign_options(const CampaignOptions& o) {
    if (o.runs < 1 || o.runs > kMaxCampaignRuns)
        throw std::invalid_argument("montecarlo: runs = " + std::to_string(o.runs) +
                                    ": must be in [1, 10000000]");
    if (o.threads < 0 || o.threads > 1024)
        throw std::invalid_argument("montecarlo: threads = " + std::to_string(o.threads) +
                                    ": must be in [0, 1024] (0 = all cores)");
    if (o.batch < 0 || o.batch > kMcBatchLanes)
        throw std::invalid_argument("montecarlo: batch = " + std::to_string(o.batch) +
                                    ": must be in [0, " + std::to_string(kMcBatchLanes) + "]");
    const std::vector<long>& v = o.indices;
    for (std::size_t k = 0; k < v.size(); ++k)
        if (v[k] < 0 || v[k] >= o.runs || (k > 0 && v[k] <= v[k - 1]))
            throw std::invalid_argument("montecarlo: run indices must increase within [0, runs)");
}

/// One campaign in flight: the workers, the reorder buffer of finished batches and what it
/// feeds (the statistics, the kept runs, the caller's sink), all in index order.
class CampaignRunner {
  public:
    CampaignRunner(const Scenario& nominal, const CampaignOptions& o, long total, int threads,
                   Campaign& c)
        : nominal_(nominal),
          o_(o),
          c_(c),
          total_(total),
          batch_(o.batch == 0 ? kMcBatchLanes : o.batch),
          batches_((total_ + batch_ - 1) / batch_),
          columns_(2 * kMcErrorCount),
          // a few batches per worker may wait for a slower one: memory bounded by the threads
          sink_(4L * threads, [this](long, std::vector<McRun>& runs) { consume(runs); }),
          threads_(threads) {
        run_opts_.method = o.method;
        if (o.keep_runs) c.results.reserve(static_cast<std::size_t>(total_));
    }
    /// Runs the workers to the end or the stop; rethrows the first error of a run or progress.
    void run(const ProgressCallback& progress);
    /// The runs through the sink: after run(), the longest finished prefix.
    long consumed() const noexcept { return consumed_; }
    bool stopped_by_request() const noexcept { return stopped_by_request_.load(); }
    /// The statistics of the consumed runs (from the kept runs, or from the columns).
    void statistics();

  private:
    /// Position k of the campaign: run k, or the k-th of the caller's indices.
    long index_at(long k) const {
        return o_.indices.empty() ? k : o_.indices[static_cast<std::size_t>(k)];
    }
    std::vector<McRun> run_batch(long b) const;
    void consume(std::vector<McRun>& runs);
    void worker();
    void request_stop() {
        stop_.store(true);
        sink_.close();  // frees the workers waiting for their turn
    }
    void wait(const ProgressCallback& progress);

    const Scenario& nominal_;
    const CampaignOptions& o_;
    Campaign& c_;
    const long total_, batch_, batches_;
    RunOptions run_opts_;
    SampleColumns columns_;  ///< filter then analytic errors, when the runs are not kept
    long consumed_ = 0;      ///< runs through the sink (only the consuming thread writes it)
    OrderedSink<std::vector<McRun>> sink_;
    const int threads_;
    std::atomic<long> next_{0}, done_{0};
    std::atomic<bool> stop_{false}, stopped_by_request_{false};
    std::exception_ptr error_, progress_error_;
    std::mutex mutex_;
    std::condition_variable cv_;
};

std::vector<McRun> CampaignRunner::run_batch(long b) const {
    const long from = b * batch_, to = std::min(total_, from + batch_);
    if (batch_ == 1) return {run_monte_carlo_one(nominal_, o_.seed, index_at(from), run_opts_)};
    std::vector<long> part(static_cast<std::size_t>(to - from));
    for (long k = from; k < to; ++k) part[static_cast<std::size_t>(k - from)] = index_at(k);
    return run_monte_carlo_batch(nominal_, o_.seed, part, run_opts_);
}

void CampaignRunner::consume(std::vector<McRun>& runs) {
    for (McRun& r : runs) {
        if (o_.sink) o_.sink(r);
        if (o_.keep_runs) {
            c_.results.push_back(std::move(r));
        } else {
            double row[2 * kMcErrorCount];
            for (int i = 0; i < kMcErrorCount; ++i) {
                row[i] = r.filter[i];
                row[kMcErrorCount + i] = r.analytic[i];
            }
            columns_.add(row);
        }
        ++consumed_;
    }
}

void CampaignRunner::worker() {
    for (;;) {
        if (stop_.load(std::memory_order_relaxed)) break;
        if (o_.stop && o_.stop()) {
            stopped_by_request_.store(true);
            request_stop();
            break;
        }
        const long b = next_.fetch_add(1, std::memory_order_relaxed);
        if (b >= batches_ || !sink_.acquire(b)) break;
        long count = 0;
        try {
            std::vector<McRun> runs = run_batch(b);
            count = static_cast<long>(runs.size());
            sink_.put(b, std::move(runs));
        } catch (...) {
            {
                std::lock_guard<std::mutex> lock(mutex_);
                if (!error_) error_ = std::current_exception();
            }
            request_stop();
        }
        done_.fetch_add(count, std::memory_order_release);
        std::lock_guard<std::mutex> lock(mutex_);
        cv_.notify_one();
    }
    std::lock_guard<std::mutex> lock(mutex_);  // wake the waiting thread once this one is done
    cv_.notify_one();
}

void CampaignRunner::wait(const ProgressCallback& progress) {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto all_done = [&] {
        return done_.load(std::memory_order_acquire) >= total_ || stop_.load();
    };
    long reported = -1;
    while (!all_done()) {
        cv_.wait_for(lock, std::chrono::milliseconds(200), all_done);
        const long d = done_.load(std::memory_order_acquire);
        if (!progress || d == reported || d >= total_) continue;
        lock.unlock();
        try {
            progress(d, total_);
        } catch (...) {
            progress_error_ = std::current_exception();
            request_stop();
        }
        lock.lock();
        reported = d;
    }
}

void CampaignRunner::run(const ProgressCallback& progress) {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads_));
    try {
        for (int t = 0; t < threads_; ++t) pool.emplace_back([this] { worker(); });
    } catch (...) {
        request_stop();
        for (auto& th : pool) th.join();
        throw;
    }
    wait(progress);
    for (auto& th : pool) th.join();
    if (error_) std::rethrow_exception(error_);
    if (progress_error_) std::rethrow_exception(progress_error_);
}

void CampaignRunner::statistics() {
    if (o_.keep_runs) {
        c_.filter_stats = error_statistics(c_.results, false);
        c_.analytic_stats = error_statistics(c_.results, true);
        return;
    }
    const std::vector<ErrorStats> st = columns_.statistics();
    for (std::size_t i = 0; i < static_cast<std::size_t>(kMcErrorCount); ++i) {
        c_.filter_stats[i] = st[i];
        c_.analytic_stats[i] = st[kMcErrorCount + i];
    }
}

}  // namespace

Campaign run_campaign(const Scenario& nominal, const CampaignOptions& o,
                      const ProgressCallback& progress) {
    check_campaign_options(o);
    const long total = o.indices.empty() ? o.runs : static_cast<long>(o.indices.size());
    const long batch = o.batch == 0 ? kMcBatchLanes : o.batch;
    const long batches = (total + batch - 1) / batch;
    Campaign c;
    c.runs = total;
    c.requested_runs = total;
    c.seed = o.seed;
    c.method = o.method;
    c.errors_instant = make_method(o.method, nominal.config(), nominal.site())->attitude_instant();
    int threads = o.threads;
    if (threads == 0) threads = static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
    threads = static_cast<int>(std::max<long>(1, std::min<long>(threads, batches)));
    c.threads = threads;
    CampaignRunner runner(nominal, o, total, threads, c);
    runner.run(progress);
    // a stop keeps the longest prefix of finished runs: a run in the middle is dropped, never
    // half-counted (the reorder buffer consumed exactly that prefix)
    if (runner.stopped_by_request() && runner.consumed() < total) {
        c.partial = true;
        c.runs = runner.consumed();
    }
    if (progress) progress(c.runs, total);
    runner.statistics();
    // after the runs, so that a stop during the set-up takes effect at once; a campaign
    // stopped before its first run has no summary to predict for (the caller reports that)
    if (o.predict && c.runs > 0) c.prediction = predict_monte_carlo(nominal, o.method, o.seed);
    if (c.runs == 0) c.prediction.source = McPredictionSource::none;
    return c;
}

}  // namespace sinsalign
