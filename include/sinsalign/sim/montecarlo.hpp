// Monte Carlo campaigns (issue 6): many independent alignments of one scenario with its
// [dispersion] spreads and random sensor errors, their error statistics, and the linearized
// prediction of each error's standard deviation to judge the sample by. No I/O: the CLI
// (apps/cli/montecarlo.cpp) reads the scenario and writes JSON/CSV/plots. docs/montecarlo.md.
//
// Reproducibility: run k draws everything (dispersed values first, then the sensor noise) from
// one stream seeded with run_stream_seed(S, k), so it depends on (S, k) alone; the finished runs
// go through a reorder buffer (OrderedSink) into the statistics strictly in index order, so the
// thread count never changes a number, and a campaign need not keep its runs (issue 21, F4).
#pragma once

#include <array>
#include <complex>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "sinsalign/estimator/noise_chain.hpp"
#include "sinsalign/estimator/observers.hpp"
#include "sinsalign/sim/dispersion.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign {

/// The six compared errors, estimate minus truth (SI, radians), in this order:
///  α_x, α_y, α_z: α̂(0) − α(0) (rad; α_y wrapped to (−π, π]);
///  ε_x3, ε_y3: ε̂_3 − ε_3^Σ (rad/s), the drift totals of (12);
///  Δa_y0: Δâ_y0 − Δa_y0^Σ (m/s²), the accelerometer total of (12).
/// Note the seed's methodical errors (20), (26), (29) are truth minus estimate: the opposite sign.
inline constexpr int kMcErrorCount = 6;
/// The most runs a campaign may have (and the largest --run K).
inline constexpr long kMaxCampaignRuns = 10000000;
using McErrors = Eigen::Array<double, kMcErrorCount, 1>;
enum McErrorIndex : int { kErrAlphaX, kErrAlphaY, kErrAlphaZ, kErrEps3X, kErrEps3Y, kErrDeltaAy0 };

/// Estimate minus truth, the one definition (the Monte Carlo, compare and the JSON's minus_truth):
/// α − α(0) with α_y wrapped into (−π, π], ε̂_3 − ε_3^Σ (x, y), Δâ_y0 − Δa_y0^Σ.
McErrors estimate_errors(const Vec3& alpha_rad, const Vec3& eps3_radps, double delta_ay0_mps2,
                         const StaticTruth& truth, const Vec3& alpha0_rad);
/// The time-domain (filter) solution's errors; `alpha0_rad` is the run's true α(0).
McErrors filter_errors(const AlignmentEstimate& f, const StaticTruth& truth,
                       const Vec3& alpha0_rad);
/// The analytic solution's errors (section 3) against the same truth.
McErrors analytic_errors(const AnalyticSolution& a, const StaticTruth& truth,
                         const Vec3& alpha0_rad);

/// One run of a campaign.
struct McRun {
    long index = 0;
    std::uint64_t stream_seed = 0;  ///< run_stream_seed(campaign seed, index)
    DispersedValues values;         ///< what this run drew
    McErrors filter = McErrors::Zero();
    McErrors analytic = McErrors::Zero();
    /// The method's own reported covariance of `filter` (AlignmentEstimate::covariance, SI, the
    /// McErrors order) when it has one (kalman, i0kf): the per-run σ a consistency test (NEES)
    /// needs. Not in the CSV, not sent between MPI ranks.
    bool has_covariance = false;
    Eigen::Matrix<double, kMcErrorCount, kMcErrorCount> covariance =
        Eigen::Matrix<double, kMcErrorCount, kMcErrorCount>::Zero();
};

/// Run `index` of the campaign seeded with `campaign_seed`: a pure function of its arguments.
McRun run_monte_carlo_one(const Scenario& nominal, std::uint64_t campaign_seed, long index,
                          const RunOptions& options = {});

/// The runs `indices` of the campaign seeded with `campaign_seed` at once: the same McRun, bit
/// for bit, as run_monte_carlo_one for each index (in the order of `indices`). Up to
/// kMcBatchLanes runs go through the 1 kHz chain (the sensors' closed form, the pulses and the
/// filter (6)) in lock-step, one SIMD lane each, sharing the disturbance's cos/sin; the 20 Hz part
/// runs per run. A batch whose runs cannot share the lock-step (sway compensation, a method that
/// reads the increments, different timing or filters) is run one by one. docs/montecarlo.md.
inline constexpr int kMcBatchLanes = 8;
std::vector<McRun> run_monte_carlo_batch(const Scenario& nominal, std::uint64_t campaign_seed,
                                         const std::vector<long>& indices,
                                         const RunOptions& options = {});

/// Sample statistics of one error over the runs: mean, standard deviation (n − 1; 0 for one run),
/// root mean square and the largest magnitude.
struct ErrorStats {
    double mean = 0.0;
    double std = 0.0;
    double rms = 0.0;
    double max_abs = 0.0;
};
using McStats = std::array<ErrorStats, kMcErrorCount>;
/// The statistics of one sample, in index order (the algorithm of error_statistics).
ErrorStats sample_statistics(const std::vector<double>& values);
/// Statistics in index order (the order of `runs`) of the filter's or the analytic errors.
McStats error_statistics(const std::vector<McRun>& runs, bool analytic);

/// An append-only temporary file (std::tmpfile: gone when closed, also when the process dies)
/// for what a long campaign or sweep would otherwise hold in memory until its end. Where no
/// temporary file can be made it keeps the bytes in memory instead (the result is the same).
class SpillFile {
  public:
    SpillFile();
    ~SpillFile();
    SpillFile(const SpillFile&) = delete;
    SpillFile& operator=(const SpillFile&) = delete;
    /// Appends; throws std::runtime_error when the file cannot be written (a full disk).
    void write(const void* data, std::size_t bytes);
    void write(const std::string& text) { write(text.data(), text.size()); }
    /// Calls chunk(data, bytes) over everything written so far, in order (pieces of any size).
    void read_all(const std::function<void(const char*, std::size_t)>& chunk);
    std::uint64_t size() const noexcept { return size_; }

  private:
    std::FILE* file_ = nullptr;
    std::vector<char> memory_;  ///< when no temporary file could be made
    std::uint64_t size_ = 0;
};

/// The statistics of several samples given row by row in index order, bit for bit those of
/// sample_statistics on each column: the first pass (shift, sums, largest magnitude) runs as the
/// rows come; the second (the deviations from the mean, known only at the end) needs every
/// value again, so the rows beyond the first `rows_in_memory` wait in a SpillFile (8 bytes per
/// value on disk instead of the whole McRun in memory).
class SampleColumns {
  public:
    static constexpr long kRowsInMemory = 1L << 15;
    explicit SampleColumns(int columns, long rows_in_memory = kRowsInMemory);
    void add(const double* row);
    long rows() const noexcept { return rows_; }
    /// sample_statistics of every column (all zero without rows).
    std::vector<ErrorStats> statistics();

  private:
    struct FirstPass {
        double shift = 0.0, sum = 0.0, sum_sq = 0.0, max_abs = 0.0;
    };
    int columns_;
    long rows_in_memory_;
    long rows_ = 0;
    std::vector<FirstPass> first_;
    std::vector<double> memory_;  ///< the first rows_in_memory_ rows
    SpillFile spill_;             ///< the rows after them
};

/// A reorder buffer (issue 21, F3/F4): items finished out of order on several threads, at
/// positions 0, 1, 2, ..., go to `consume` strictly in position order, one call at a time (on
/// the thread whose put() made the next position ready). A producer acquires its position
/// first and waits while it lies `window` or more positions ahead of the next to consume, so
/// at most `window` items wait here whatever the count.
template <class T>
class OrderedSink {
  public:
    OrderedSink(long window, std::function<void(long position, T& item)> consume)
        : window_(window), consume_(std::move(consume)) {}
    /// Blocks until `position` < consumed() + window or close(); false once closed.
    bool acquire(long position) {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [&] { return closed_ || position < next_ + window_; });
        return !closed_;
    }
    /// Item `position` is finished: buffered, and consumed with every buffered successor when it
    /// is the next. What `consume` throws propagates here (and nothing more is consumed).
    void put(long position, T item) {
        std::unique_lock<std::mutex> lock(mutex_);
        if (failed_) return;
        buffer_.emplace(position, std::move(item));
        if (draining_) return;  // the thread draining now takes it in turn
        draining_ = true;
        try {
            for (auto it = buffer_.begin(); it != buffer_.end() && it->first == next_;
                 it = buffer_.begin()) {
                T x = std::move(it->second);
                buffer_.erase(it);
                const long at = next_;
                lock.unlock();
                consume_(at, x);  // outside the lock: the producers go on meanwhile
                lock.lock();
                ++next_;
                cv_.notify_all();
            }
        } catch (...) {
            if (!lock.owns_lock()) lock.lock();
            draining_ = false;
            failed_ = closed_ = true;
            buffer_.clear();
            cv_.notify_all();
            throw;
        }
        draining_ = false;
    }
    /// Wakes every waiting producer; acquire() is false from now on (put() still consumes).
    void close() {
        std::lock_guard<std::mutex> lock(mutex_);
        closed_ = true;
        cv_.notify_all();
    }
    /// Positions consumed so far: the longest finished prefix once the producers are done.
    long consumed() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return next_;
    }

  private:
    long window_;
    std::function<void(long, T&)> consume_;
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::map<long, T> buffer_;
    long next_ = 0;
    bool draining_ = false, closed_ = false, failed_ = false;
};

/// Where a campaign's predicted σ comes from.
enum class McPredictionSource {
    chain_model,  ///< the seed's observers: the analytic Jacobian and the Luenberger chain's T_eff
    covariance,   ///< a Kalman-type method: its own reported covariance (random part)
    noise_model,  ///< i0: its fit's noise model with the scenario's densities (random part)
    none,         ///< the method reports no uncertainty: nothing is predicted
};
const char* prediction_source_name(McPredictionSource s) noexcept;

/// The linearized prediction of the campaign's statistics.
struct McPrediction {
    std::string method = "luenberger";  ///< the method the prediction is for
    McPredictionSource source = McPredictionSource::chain_model;
    McErrors nominal_error = McErrors::Zero();  ///< analytic error of the nominal scenario
    McErrors mean = McErrors::Zero();           ///< nominal + the second-order shift ½ tr(HΣ)
    /// From the [dispersion] spreads: the linear term Σ (J_j σ_j)² and the second-order term
    /// ½ Σ (H_jk σ_j σ_k)² (H the Hessian of the analytic error, by central differences).
    McErrors std_dispersion = McErrors::Zero();
    McErrors std_dispersion_linear = McErrors::Zero();  ///< the linear term alone
    McErrors std_random = McErrors::Zero();             ///< from the random sensor errors
    McErrors std_total = McErrors::Zero();              ///< √(dispersion² + random²)
    /// ∂ analytic error / ∂ (Δa_1, ε_1, δK_m^W, δK_m^φ, α(0)), each x, y, z: 15 columns, central
    /// differences on static_truth + analytic_alignment.
    Eigen::Matrix<double, kMcErrorCount, 15> jacobian_dispersion;
    /// ∂ analytic estimate / ∂ reading (Ω_1^c x, y, z, a_1^c x, y, z): the DC gains of the noise
    /// paths (the truth stays put when only the readings are noisy).
    Eigen::Matrix<double, kMcErrorCount, 6> jacobian_reading;
    std::array<double, kNoisePathCount> t_eff_s{};        ///< NoiseChainModel, per NoisePath
    std::array<double, kNoisePathCount> t_loop_only_s{};  ///< the closed forms, per NoisePath
    double window_s = 0.0;
};

/// The prediction for a scenario: dispersion through the Jacobian, random errors through the
/// Jacobian of the readings and the chain model (docs/montecarlo.md). Phase dispersion is not
/// predicted (the analytic solution does not see the disturbance).
McPrediction predict_monte_carlo(const Scenario& nominal);
/// The prediction for the campaign's method: the chain model for the seed's observers; for a
/// method with a covariance, the same dispersion part (every unbiased method shares the analytic
/// limit's errors) and the random part from the covariance the method reports on the nominal
/// scenario (one simulated run, run 0 of the campaign seed); for i0 the same dispersion part and
/// the random part from its fit's noise model (i0_noise_covariance, no run); for a method with
/// neither, none (source none, every σ zero).
McPrediction predict_monte_carlo(const Scenario& nominal, const std::string& method,
                                 std::uint64_t seed = 1);

struct CampaignOptions {
    long runs = 100;                    ///< >= 1
    std::uint64_t seed = 1;             ///< the campaign seed S
    int threads = 0;                    ///< worker threads; 0 = all cores
    std::string method = "luenberger";  ///< the alignment method of every run
    /// Polled between batches of runs (on the workers; must be cheap and thread-safe): true
    /// stops the campaign, which then keeps the longest prefix 0..k−1 of finished runs
    /// (Campaign::partial). Empty: never stops.
    std::function<bool()> stop;
    /// Only these run indices (each in [0, runs), increasing), e.g. one MPI rank's share; empty
    /// = all of 0..runs−1. With a subset the statistics are those of the subset and `partial`
    /// refers to the subset's own prefix.
    std::vector<long> indices;
    /// Runs per lock-step batch (1 = the scalar path, run_monte_carlo_one); 0 = kMcBatchLanes.
    int batch = 0;
    bool predict = true;  ///< compute Campaign::prediction (predict_monte_carlo)
    /// Keep every run in Campaign::results (tests, the Python module, paired reports). false:
    /// only the statistics and `sink` see the runs, and the campaign's memory is bounded by the
    /// runs in flight instead of growing with `runs` (the CLI's montecarlo, issue 21 F4).
    bool keep_runs = true;
    /// Called with every run of the summary (the prefix 0..k-1 after a stop) in index order, one
    /// call at a time, on a worker thread (e.g. the per-run CSV). What it throws stops the
    /// campaign and comes out of run_campaign.
    std::function<void(const McRun&)> sink;
};

/// Called on the calling thread while the workers run (about every 0.2 s) and once at the end.
using ProgressCallback = std::function<void(long done, long total)>;

struct Campaign {
    /// Runs in the summary: all requested ones, or k after a stop (the finished prefix).
    long runs = 0;
    long requested_runs = 0;
    /// stopped: the summary is that of the prefix 0..k−1 of the requested runs (k = runs; 0 when
    /// the stop came before the first run finished: then every statistic is meaningless and
    /// nothing is predicted)
    bool partial = false;
    std::uint64_t seed = 0;
    std::string method = "luenberger";  ///< the alignment method of every run
    /// The instant of the method's attitude, and so of the truth its errors are taken against:
    /// the mean attitude α(0) (record_mean) or the true attitude at the last sample.
    AttitudeInstant errors_instant = AttitudeInstant::record_mean;
    int threads = 0;             ///< workers used (not part of any result)
    std::vector<McRun> results;  ///< by index (empty unless CampaignOptions::keep_runs)
    McStats filter_stats{};
    McStats analytic_stats{};
    McPrediction prediction;
};

/// Runs the campaign: `threads` workers pull batches of run indices from an atomic counter, the
/// finished batches reach the statistics (and the sink) through an OrderedSink in index order.
/// The set-up is O(1) in `runs` (no per-run array; the prediction is computed after the runs,
/// and not at all when none finished), so a stop comes into effect at once. Throws
/// std::invalid_argument for bad options (runs < 1 or > 1e7, threads < 0 or > 1024); an exception
/// in a run stops the campaign and is rethrown here after every worker has finished.
Campaign run_campaign(const Scenario& nominal, const CampaignOptions& options,
                      const ProgressCallback& progress = {});

}  // namespace sinsalign
