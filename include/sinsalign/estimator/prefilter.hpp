// The onboard prefilter of the seed, eqs (6)-(10): cumulative readings at T1 in, the 20 Hz
// stream of rates and accelerations out (docs/sensor_chain.md). Estimator side: it knows only
// the design (filters.hpp) and the timing.
#pragma once

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/filters.hpp"
#include "sinsalign/estimator/method.hpp"

namespace sinsalign {

/// Eqs (6)-(10). The filter (6) runs on the cumulative readings as in the seed. It starts at
/// rest at zero (the readings start at zero); its ramp transient has decayed long before the
/// observers start (docs/sensor_chain.md gives the settling time). The filter (9) is started at
/// the first T step at or after `t_filter_start_s` from the steady state of its input there
/// (IirFilter::reset); before that its output is its input.
class Prefilter {
  public:
    Prefilter() = default;
    Prefilter(const SeedFilters& filters, const Timing& timing, double t_filter_start_s);

    /// Feeds the cumulative readings at the end of one T1 tick. Returns true when a T step has
    /// completed; then rate_raw() and rate() hold its outputs.
    bool tick(const Array6& cumulative) noexcept {
        const Array6& y = f_t1_.step(cumulative);  // (6)
        if (++k_ < ratio_) return false;
        return complete_step(y);
    }
    /// The part of tick() after the filter (6), for a caller that runs (6) itself (the lock-step
    /// Monte Carlo batch, montecarlo.hpp: run_monte_carlo_batch): `ticks` T1 ticks (at most up to
    /// the next T step) have passed, the last of which gave the filter (6) output `y`. The same
    /// numbers as `ticks` calls of tick().
    bool tick_filtered(const Array6& y, int ticks = 1) noexcept;

    const Array6& rate_raw() const noexcept { return raw_; }  ///< (8): Ω_1^ПФ, a_1^ПФ
    const Array6& rate() const noexcept { return out_; }      ///< (9): Ω_1^Φ, a_1^Φ
    long steps() const noexcept { return n_t_; }              ///< T steps completed

  private:
    /// The T step at the end of a T1 tick: (8), (9).
    bool complete_step(const Array6& y) noexcept;
    IirFilter<6> f_t1_;
    IirFilter<6> f_t_;
    int ratio_ = 50;
    double step_period_s_ = 0.05;
    long start_step_ = 0;
    int k_ = 0;
    long n_t_ = 0;
    Array6 y_prev_ = Array6::Zero();
    Array6 raw_ = Array6::Zero();
    Array6 out_ = Array6::Zero();
};

}  // namespace sinsalign
