#include "sinsalign/sim/sensor_sim.hpp"

#include <cmath>

namespace sinsalign {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
}  // namespace

// The count E{x/w} of (5) is a floor per channel: one instruction with SSE4.1 (roundpd), a
// dozen without. The per-tick reading is compiled twice and chosen once at load time; floor is
// exact either way, so the two give the same bits (as the Monte Carlo batch's kernels do).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(SINSALIGN_SANITIZE)
#define SINSALIGN_FLOOR_CLONES __attribute__((target_clones("sse4.1", "default")))
#else
#define SINSALIGN_FLOOR_CLONES
#endif

void cos_sin_cycles(double cycles, double& c, double& s) {
    const double frac = cycles - std::floor(cycles);
    c = std::cos(kTwoPi * frac);
    s = std::sin(kTwoPi * frac);
}

SensorSimulator::SensorSimulator(const AlignmentConfig& cfg, const SimulationTruth& sc,
                                 const StaticTruth& truth)
    : q_0_1_(truth.q_0_1), t1_s_(cfg.timing.sample_period_s) {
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
        nominal_[i] = cfg.pulses.gyro_rad;
        nominal_[3 + i] = cfg.pulses.accel_mps;
        weight_[i] = (1.0 + sc.gyro.scale_error[i]) * cfg.pulses.gyro_rad;
        weight_[3 + i] = (1.0 + sc.accel.scale_error[i]) * cfg.pulses.accel_mps;
    }
    f_t1_ = f * t1_s_;
    cos_sin_cycles(f_t1_, cos_step_, sin_step_);
    resync_every_ = cfg.timing.ratio() > 0 ? cfg.timing.ratio() : 50;
    resync_in_ = resync_every_;
}

void SensorSimulator::add_random_errors(const RandomErrors& r, const Rng& rng) {
    if (r.any()) noise_.emplace(r, t1_s_, rng);
}

void SensorSimulator::add_sway(const SwayParams& p, const Site& site, const Quat& q_0_1_mean,
                               std::uint64_t seed) {
    if (p.any()) sway_.emplace(p, site, q_0_1_mean, t1_s_, seed);
}

Array6 SensorSimulator::true_cumulative_at(double t_s) const {
    double c, s;
    cos_sin_cycles(f_t1_ / t1_s_ * t_s, c, s);
    return rate_ * t_s + amp_cos_ * (1.0 - c) + amp_sin_ * s;
}

inline void SensorSimulator::advance() noexcept {  // (used only here)
    ++n_;
    // cos ωt, sin ωt by rotation, re-synchronised with the exact value every T step so that the
    // rounding of the recurrence never accumulates.
    advance_cos_sin(c_, s_, cos_step_, sin_step_, resync_in_, resync_every_, f_t1_, n_);
    const double t = static_cast<double>(n_) * t1_s_;
    x_ = rate_ * t + amp_cos_ * (1.0 - c_) + amp_sin_ * s_;
    if (sway_) x_ += sway_->next();
    if (noise_) noise_->add(x_);
}

const PulseCounts& SensorSimulator::next() noexcept {
    advance();
    for (int i = 0; i < 6; ++i) {  // exact: |floor| < 2^63 (the counts' own range)
        floor_[i] = std::floor(x_[i] / weight_[i]);
        counts_[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(floor_[i]);
    }
    return counts_;
}

SINSALIGN_FLOOR_CLONES void SensorSimulator::next_reading(Array6& cumulative) noexcept {
    advance();
    // the reading = counts × nominal weights: an integer-valued double times a weight is the
    // same product as the integer's; the integer counts are not formed on this path
    for (int i = 0; i < 6; ++i) floor_[i] = std::floor(x_[i] / weight_[i]);
    cumulative = floor_ * nominal_;
}

}  // namespace sinsalign
