#include "sinsalign/sensor_chain.hpp"

#include <cmath>

namespace sinsalign {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

/// cos and sin of 2π·(cycles), reduced to a fraction of a cycle first so that a phase of many
/// thousand cycles keeps full precision.
void cos_sin_cycles(double cycles, double& c, double& s) {
    const double frac = cycles - std::floor(cycles);
    c = std::cos(kTwoPi * frac);
    s = std::sin(kTwoPi * frac);
}
}  // namespace

SensorSimulator::SensorSimulator(const Scenario& sc, const StaticTruth& truth)
    : t1_s_(sc.timing.t1_s) {
    const double f = sc.disturbance_frequency_hz;
    const double w = kTwoPi * f;
    for (int i = 0; i < 3; ++i) {
        rate_[i] = truth.omega_1s[i];
        rate_[3 + i] = truth.a_1s[i];
        const double amp_g = sc.gyro.disturbance[i];
        const double amp_a = sc.accel.disturbance[i];
        const double ph = sc.disturbance_phase_rad[i];
        if (f > 0.0) {
            amp_cos_[i] = amp_g / w * std::cos(ph);
            amp_sin_[i] = amp_g / w * std::sin(ph);
            amp_cos_[3 + i] = amp_a / w * std::cos(ph);
            amp_sin_[3 + i] = amp_a / w * std::sin(ph);
        } else {  // f = 0: the "disturbance" is the constant A sin Φ
            amp_cos_[i] = amp_sin_[i] = amp_cos_[3 + i] = amp_sin_[3 + i] = 0.0;
            rate_[i] += amp_g * std::sin(ph);
            rate_[3 + i] += amp_a * std::sin(ph);
        }
        nominal_[i] = sc.gyro.quantum;
        nominal_[3 + i] = sc.accel.quantum;
        weight_[i] = (1.0 + sc.gyro.scale_error[i]) * sc.gyro.quantum;
        weight_[3 + i] = (1.0 + sc.accel.scale_error[i]) * sc.accel.quantum;
    }
    f_t1_ = f * t1_s_;
    cos_sin_cycles(f_t1_, cos_step_, sin_step_);
    resync_every_ = sc.timing.ratio() > 0 ? sc.timing.ratio() : 50;
}

Array6 SensorSimulator::true_cumulative_at(double t_s) const {
    double c, s;
    cos_sin_cycles(f_t1_ / t1_s_ * t_s, c, s);
    return rate_ * t_s + amp_cos_ * (1.0 - c) + amp_sin_ * s;
}

const PulseCounts& SensorSimulator::next() noexcept {
    ++n_;
    // cos ωt, sin ωt by rotation, re-synchronised with the exact value every T step so that the
    // rounding of the recurrence never accumulates.
    if (n_ % resync_every_ == 0) {
        cos_sin_cycles(f_t1_ * static_cast<double>(n_), c_, s_);
    } else {
        const double c = c_ * cos_step_ - s_ * sin_step_;
        s_ = s_ * cos_step_ + c_ * sin_step_;
        c_ = c;
    }
    const double t = static_cast<double>(n_) * t1_s_;
    x_ = rate_ * t + amp_cos_ * (1.0 - c_) + amp_sin_ * s_;
    if (noise_ != nullptr) noise_->add(x_);
    for (int i = 0; i < 6; ++i) {
        counts_[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(std::floor(x_[i] / weight_[i]));
    }
    return counts_;
}

Prefilter::Prefilter(const SeedFilters& filters, const Timing& timing, double t_filter_start_s)
    : f_t1_(filters.t1), f_t_(filters.t), ratio_(timing.ratio()), t_s_(timing.t_s) {
    start_step_ = std::lround(std::ceil(t_filter_start_s / timing.t_s - 1e-9));
    if (start_step_ < 1) start_step_ = 1;
}

bool Prefilter::tick(const Array6& cumulative) noexcept {
    const Array6& y = f_t1_.step(cumulative);  // (6)
    if (++k_ < ratio_) return false;
    k_ = 0;
    ++n_t_;
    raw_ = (y - y_prev_) / t_s_;  // (8)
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
