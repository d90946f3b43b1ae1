// A simulated alignment (simulation side): the truth, its sensors, and the pipeline run on them
// through the one run path (pipeline.hpp: run_pipeline). Also the random stream of a run.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sinsalign/estimator/pipeline.hpp"
#include "sinsalign/sim/methodical_errors.hpp"
#include "sinsalign/sim/random.hpp"
#include "sinsalign/sim/scenario.hpp"
#include "sinsalign/sim/sensor_sim.hpp"

namespace sinsalign {

/// A simulated alignment of a scenario: truth, analytic solution and the method's estimate.
struct AlignmentRun {
    StaticTruth truth;
    AnalyticSolution analytic;
    MethodErrors method;
    AlignmentEstimate filter;  ///< the chosen method's estimate (JSON key "filter")
    /// The true attitude at the last sample (sway included): the truth of the hand-over.
    Quat truth_hand_over_q_0_1 = Quat::Identity();
    std::vector<HistoryRow> history;
};

/// How a simulated run is made.
struct RunOptions {
    std::string method = "luenberger";
    /// The random stream: run `run_index` of the campaign seeded with `seed` (random.hpp:
    /// run_stream_seed). `align --seed S` is run 0 of campaign S with the nominal values;
    /// `align --seed S --run K` replays run K with its dispersed values.
    std::uint64_t seed = 0;
    long run_index = 0;
    bool keep_history = false;
    /// Measure the readings' noise on the record (Aligner::measure_noise), for the σ of a method
    /// without a covariance of its own; off in campaigns, which predict σ from the truth.
    bool measure_noise = false;
};

/// The truth part of a run from the scenario: static truth, analytic solution of the true mean
/// readings and its methodical errors.
AlignmentRun static_run(const Scenario& s);

/// The sensors of run `run_index` of campaign `seed`: the random errors drawn from
/// noise_stream(), the random sway from a stream of its own (sway_seed()).
SensorSimulator make_sensors(const Scenario& s, const StaticTruth& truth, std::uint64_t seed,
                             long run_index);

/// The random stream of a run after its dispersion draws (which sample_dispersion makes, 18
/// numbers, whether or not a spread is set): what the sensors' random errors draw from.
Rng noise_stream(const Scenario& s, std::uint64_t seed, long run_index);

/// The stream of the flight's sensors' random errors for run `run_index` of campaign `seed`: a
/// stream of its own (splitmix64 of the run's seed), so the flight never shifts the alignment's
/// numbers.
inline Rng flight_stream(std::uint64_t seed, long run_index) {
    return Rng(splitmix64(run_stream_seed(seed, static_cast<std::uint64_t>(run_index)) ^
                          0x6a09e667f3bcc909ULL));
}

/// The seed of the random sway of a run: its own stream, so the sway never shifts the noise.
inline std::uint64_t sway_seed(std::uint64_t seed, long run_index) {
    return splitmix64(run_stream_seed(seed, static_cast<std::uint64_t>(run_index)) ^
                      0xbb67ae8584caa73bULL);
}

/// A ReadingSource of simulated pulses: the counts of SensorSimulator times the nominal weights.
class SimulatedSource final : public ReadingSource {
  public:
    explicit SimulatedSource(SensorSimulator sim) : sim_(std::move(sim)) {}
    bool next(Array6& cumulative) noexcept override {
        sim_.next_reading(cumulative);
        return true;
    }
    const SensorSimulator& simulator() const noexcept { return sim_; }

  private:
    SensorSimulator sim_;
};

/// Simulates the scenario's sensors (with the random errors of the options' stream) for the
/// whole run and aligns on them with the chosen method. The scenario's values are used as they
/// are (a Monte Carlo run passes its dispersed scenario and its stream).
AlignmentRun simulate_alignment(const Scenario& s, const RunOptions& o = {});

/// Every method on the same simulated pulses (`sinsalign compare`): one simulation, one shared
/// prefilter and coarse start, a track per method.
struct ComparisonRun {
    AlignmentRun truth;  ///< truth, analytic limit, the true hand-over attitude (no filter)
    std::vector<AlignmentEstimate> estimates;        ///< one per method, in `methods` order
    std::vector<std::vector<HistoryRow>> histories;  ///< when o.keep_history
};
ComparisonRun compare_methods(const Scenario& s, const std::vector<std::string>& methods,
                              const RunOptions& o = {});

}  // namespace sinsalign
