#include "sinsalign/estimator/prefilter.hpp"

namespace sinsalign {

Prefilter::Prefilter(const SeedFilters& filters, const Timing& timing, double t_filter_start_s)
    : f_t1_(filters.t1),
      f_t_(filters.t),
      ratio_(timing.ratio()),
      step_period_s_(timing.step_period_s) {
    start_step_ = step_at(t_filter_start_s, timing.step_period_s);
    if (start_step_ < 1) start_step_ = 1;
}

bool Prefilter::tick_filtered(const Array6& y, int ticks) noexcept {
    k_ += ticks;
    if (k_ < ratio_) return false;
    return complete_step(y);
}

bool Prefilter::complete_step(const Array6& y) noexcept {
    k_ = 0;
    ++n_t_;
    raw_ = (y - y_prev_) / step_period_s_;  // (8)
    y_prev_ = y;
    if (n_t_ < start_step_) {
        out_ = raw_;
    } else {
        if (n_t_ == start_step_) f_t_.reset(raw_);
        out_ = f_t_.step(raw_);  // (9)
    }
    return true;
}

}  // namespace sinsalign
