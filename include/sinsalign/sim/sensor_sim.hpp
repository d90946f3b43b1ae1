// The simulated sensors (simulation side): harmonic disturbances (3) integrated in closed form,
// the random errors, the launcher's sway, and the pulse outputs (5). docs/sensor_chain.md. The
// onboard filters that read these pulses are in prefilter.hpp; nothing here includes them.
#pragma once

#include <optional>

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/readings.hpp"
#include "sinsalign/sim/random.hpp"
#include "sinsalign/sim/sensor.hpp"
#include "sinsalign/sim/sway.hpp"
#include "sinsalign/sim/truth.hpp"

namespace sinsalign {

class SensorLanes;  // the lock-step Monte Carlo batch (src/sim/montecarlo_batch.cpp)

/// cos and sin of 2π·cycles, reduced to a fraction of a cycle first so that a phase of many
/// thousand cycles keeps full precision (the simulator's exact re-synchronisation).
void cos_sin_cycles(double cycles, double& c, double& s);

/// One tick of (c, s) = (cos ωt, sin ωt) by rotation through (cos_step, sin_step) = (cos ωT1,
/// sin ωT1); when the countdown `resync_in` reaches 0, the exact values at tick n (cos_sin_cycles
/// of f T1 · n) instead and the countdown restarts at `every`, so that the recurrence's rounding
/// never accumulates (the sensors, the sway and the Monte Carlo batch).
inline void advance_cos_sin(double& c, double& s, double cos_step, double sin_step, int& resync_in,
                            int every, double f_t1, long n) noexcept {
    if (--resync_in == 0) {
        cos_sin_cycles(f_t1 * static_cast<double>(n), c, s);
        resync_in = every;
    } else {
        const double cn = c * cos_step - s * sin_step;
        s = s * cos_step + c * sin_step;
        c = cn;
    }
}

/// Simulates the pulse outputs of a stationary sensor block, eqs (2), (3), (5): the true angle
/// and velocity φ_1(t), W_1(t) are integrated in closed form,
///   φ_1,i(t) = Ω_1S,i t + (B_i/ω)(cos Φ_i − cos(ωt + Φ_i)),   ω = 2πf,
/// and the count is E{φ_1,i / ((1 + δK_m,i) Δφ_H1)} (floor) of the cumulative value, so the
/// quantization error is below one pulse at every tick and never accumulates.
class SensorSimulator {
  public:
    /// The sensors of a body at rest with the truth's attitude and errors; the pulse weights are
    /// the configuration's nominal ones times (1 + δK_m).
    SensorSimulator(const AlignmentConfig& config, const SimulationTruth& truth,
                    const StaticTruth& static_truth);

    /// Adds the random errors (random.hpp), drawn from `rng` (copied: the simulator owns its
    /// stream). Nothing is added, and no number drawn, when `r.any()` is false.
    void add_random_errors(const RandomErrors& r, const Rng& rng);
    /// Adds the launcher's physical sway (sway.hpp): the body turns about the pivot around its
    /// mean attitude q_0_1_mean; the random part draws from `seed`. Nothing when !p.any().
    void add_sway(const SwayParams& p, const Site& site, const Quat& q_0_1_mean,
                  std::uint64_t seed);

    /// Advances one T1 tick and returns the cumulative counts at its end (t = n·T1, n >= 1).
    const PulseCounts& next() noexcept;
    /// next(), then reading(): the same numbers, without the round trip through the integers.
    void next_reading(Array6& cumulative) noexcept;
    /// The readings of the last tick's counts: counts × nominal weights.
    void reading(Array6& cumulative) const noexcept { cumulative = floor_ * nominal_; }
    /// The true cumulative φ_1, W_1 at the end of the last tick (before quantization).
    const Array6& true_cumulative() const noexcept { return x_; }
    long tick() const noexcept { return n_; }
    /// The body's true attitude q_0_1 at the end of the last tick: the static S_α, or the swaying
    /// body's q_0_1m ∘ exp(θ(t)) (sway.hpp) — the truth of a hand-over at this instant.
    Quat attitude() const { return sway_ ? sway_->attitude() : q_0_1_; }
    /// Nominal pulse weights Δφ_H1, ΔW_H1 (what a reading multiplies a count by).
    const Array6& nominal_weights() const noexcept { return nominal_; }

    /// The closed form at an arbitrary time (for tests; not the per-tick path).
    Array6 true_cumulative_at(double t_s) const;

  private:
    void advance() noexcept;
    friend class SensorLanes;  // reads the constants below to run many simulators in lock-step
    Array6 rate_;              ///< Ω_1S, a_1S (+ A sin Φ when f = 0)
    Array6 amp_cos_;           ///< (A/ω) cos Φ
    Array6 amp_sin_;           ///< (A/ω) sin Φ
    Array6 weight_;            ///< actual pulse weight (1 + δK_m) × nominal
    Array6 nominal_;
    Quat q_0_1_;  ///< the static body's S_α
    double t1_s_;
    double f_t1_;  ///< f·T1, cycles per tick
    double cos_step_, sin_step_;
    double c_ = 1.0, s_ = 0.0;  ///< cos ωt, sin ωt at the current tick
    int resync_every_;
    int resync_in_;  ///< ticks to the next re-synchronisation (n_ % resync_every_ == 0 then)
    long n_ = 0;
    Array6 x_ = Array6::Zero();
    Array6 floor_ = Array6::Zero();  ///< the last tick's counts as doubles (exact)
    PulseCounts counts_{};           ///< the same as integers (next() only)
    std::optional<RandomSensorErrors> noise_;
    std::optional<SwayMotion> sway_;
};

}  // namespace sinsalign
