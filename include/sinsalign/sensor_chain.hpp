// The time-domain sensor chain: harmonic disturbances (3) integrated in closed form, pulse
// outputs (5), the Chebyshev filter at T1 (6)-(7), differencing to rates (8) and the filter at
// T (9)-(10). docs/sensor_chain.md.
#pragma once

#include <array>
#include <cstdint>

#include "sinsalign/filters.hpp"
#include "sinsalign/scenario.hpp"
#include "sinsalign/sensor.hpp"

namespace sinsalign {

/// Six channels in a fixed order: gyro x, y, z (rad or rad/s), then accelerometer x, y, z
/// (m/s or m/s²), all in the instrument frame 1.
using Array6 = Eigen::Array<double, 6, 1>;
/// Cumulative pulse counts of the six channels, the integers of (5).
using PulseCounts = std::array<std::int64_t, 6>;

/// Random-error generator hook (issue 6). Called once per T1 tick; adds to the six cumulative
/// true increments (rad, m/s) before quantization. Must not allocate or throw.
class NoiseSource {
public:
    virtual ~NoiseSource() = default;
    virtual void add(Array6& cumulative_true) noexcept = 0;
};

/// Simulates the pulse outputs of a stationary sensor block, eqs (2), (3), (5): the true angle
/// and velocity φ_1(t), W_1(t) are integrated in closed form,
///   φ_1,i(t) = Ω_1S,i t + (B_i/ω)(cos Φ_i − cos(ωt + Φ_i)),   ω = 2πf,
/// and the count is E{φ_1,i / ((1 + δK_m,i) Δφ_H1)} (floor) of the cumulative value, so the
/// quantization error is below one pulse at every tick and never accumulates.
class SensorSimulator {
public:
    SensorSimulator(const Scenario& s, const StaticTruth& truth);

    /// Advances one T1 tick and returns the cumulative counts at its end (t = n·T1, n >= 1).
    const PulseCounts& next() noexcept;
    /// The true cumulative φ_1, W_1 at the end of the last tick (before quantization).
    const Array6& true_cumulative() const noexcept { return x_; }
    long tick() const noexcept { return n_; }
    /// Nominal pulse weights Δφ_H1, ΔW_H1 (what a reading multiplies a count by).
    const Array6& nominal_weights() const noexcept { return nominal_; }
    void set_noise(NoiseSource* noise) noexcept { noise_ = noise; }

    /// The closed form at an arbitrary time (for tests; not the per-tick path).
    Array6 true_cumulative_at(double t_s) const;

private:
    Array6 rate_;     ///< Ω_1S, a_1S (+ A sin Φ when f = 0)
    Array6 amp_cos_;  ///< (A/ω) cos Φ
    Array6 amp_sin_;  ///< (A/ω) sin Φ
    Array6 weight_;   ///< actual pulse weight (1 + δK_m) × nominal
    Array6 nominal_;
    double t1_s_;
    double f_t1_;     ///< f·T1, cycles per tick
    double cos_step_, sin_step_;
    double c_ = 1.0, s_ = 0.0;  ///< cos ωt, sin ωt at the current tick
    int resync_every_;
    long n_ = 0;
    Array6 x_ = Array6::Zero();
    PulseCounts counts_{};
    NoiseSource* noise_ = nullptr;
};

/// Eqs (6)-(10): cumulative readings φ_1*, W_1* at T1 in, filtered rates at T out.
/// The filter (6) runs on the cumulative readings as in the seed. It starts at rest at zero (the
/// readings start at zero); its ramp transient has decayed long before the observers start
/// (docs/sensor_chain.md gives the settling time). The filter (9) is started at the first T step
/// at or after `t_filter_start_s` from the steady state of its input there; before that its
/// output is its input.
class Prefilter {
public:
    Prefilter() = default;
    Prefilter(const SeedFilters& filters, const Timing& timing, double t_filter_start_s);

    /// Feeds the cumulative readings at the end of one T1 tick. Returns true when a T step has
    /// completed; then rate_raw() and rate() hold its outputs.
    bool tick(const Array6& cumulative) noexcept;

    const Array6& rate_raw() const noexcept { return raw_; }   ///< (8): Ω_1^ПФ, a_1^ПФ
    const Array6& rate() const noexcept { return out_; }       ///< (9): Ω_1^Φ, a_1^Φ
    long steps() const noexcept { return n_t_; }               ///< T steps completed

private:
    IirFilter<6> f_t1_;
    IirFilter<6> f_t_;
    int ratio_ = 50;
    double t_s_ = 0.05;
    long start_step_ = 0;
    int k_ = 0;
    long n_t_ = 0;
    Array6 y_prev_ = Array6::Zero();
    Array6 raw_ = Array6::Zero();
    Array6 out_ = Array6::Zero();
};

}  // namespace sinsalign
