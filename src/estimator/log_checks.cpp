#include "sinsalign/estimator/log_checks.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "sinsalign/core/text.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign {

namespace {

using namespace units;
using Window = LogChecker::Window;

constexpr double kArcsec = 1.0 / kRadPerArcsec;

std::string num(const char* f, double v) { return format_number(f, v); }

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const std::size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
    const double hi = v[m];
    if (v.size() % 2 == 1) return hi;
    const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
    return 0.5 * (lo + hi);
}

Vec3 median3(const std::vector<Vec3>& v) {
    Vec3 m;
    for (int i = 0; i < 3; ++i) {
        std::vector<double> c;
        c.reserve(v.size());
        for (const Vec3& x : v) c.push_back(x[i]);
        m[i] = median(std::move(c));
    }
    return m;
}

double angle_between(const Vec3& a, const Vec3& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

/// The findings of a record, at most LogChecker::kMaxFindings: refusals before warnings before
/// notes, and within each the largest value over its threshold.
class Findings {
  public:
    explicit Findings(LogCheckResult& r) : r_(r) {}
    LogFinding* add(Severity s, const char* code, std::string msg, double value, double threshold) {
        ++r_.findings_total;
        LogFinding x;
        x.severity = s;
        x.code = code;
        x.message = std::move(msg);
        x.value = value;
        x.threshold = threshold;
        auto& v = r_.findings;
        if (v.size() == LogChecker::kMaxFindings) {
            const auto least = std::min_element(v.begin(), v.end(), worse);
            if (!worse(*least, x)) return &scratch_;
            v.erase(least);
        }
        v.push_back(std::move(x));
        return &v.back();
    }
    /// a before b when a is the less severe or, as severe, the smaller over its threshold.
    static bool worse(const LogFinding& a, const LogFinding& b) {
        if (a.severity != b.severity) return a.severity < b.severity;
        return ratio(a) < ratio(b);
    }
    static double ratio(const LogFinding& f) {
        return f.threshold > 0.0 ? std::abs(f.value) / f.threshold : std::abs(f.value);
    }
    void sort() {
        std::sort(r_.findings.begin(), r_.findings.end(),
                  [](auto& a, auto& b) { return worse(b, a); });
    }

  private:
    LogCheckResult& r_;
    LogFinding scratch_;  ///< a finding beyond the kept ones (counted, not kept)
};

/// The motion across the boundaries of windows [k0, k1) of a record with mean rate ω̄.
struct Motion {
    std::vector<Vec3> dev;  ///< turn less the median turn, rad
    std::vector<Vec3> dir;  ///< direction of each window's mean specific force
    std::vector<double> turn_a, tilt_a, force_a;  ///< per boundary: arcsec, arcsec, m/s² (signed)
    double turn_median = 0.0, tilt_median = 0.0, force_median = 0.0;
    double turn_warn = 0.0, tilt_warn = 0.0, force_warn = 0.0;
    double turn_refuse = 0.0, tilt_refuse = 0.0, force_refuse = 0.0;
    std::size_t boundaries() const { return turn_a.size(); }
    bool refused(std::size_t k) const {
        return turn_a[k] > turn_refuse || tilt_a[k] > tilt_refuse ||
               std::abs(force_a[k]) > force_refuse;
    }
};

Motion analyse_motion(const std::vector<Window>& w, std::size_t k0, std::size_t k1,
                      const Vec3& omega, const LogCheckThresholds& th, double t1) {
    Motion m;
    const std::size_t nb = k1 > k0 + 1 ? k1 - k0 - 1 : 0;
    if (nb == 0) return m;
    std::vector<Vec3> turn(nb), force(nb + 1);
    for (std::size_t k = 0; k <= nb; ++k) {
        const Window& a = w[k0 + k];
        const Array6 start = k0 + k == 0 ? Array6::Zero().eval() : w[k0 + k - 1].end_cumulative;
        force[k] =
            (a.end_cumulative - start).tail<3>().matrix() / (static_cast<double>(a.ticks) * t1);
        if (k == nb) break;
        const Window& b = w[k0 + k + 1];
        const Array6 delta = b.mean_cumulative - a.mean_cumulative;
        turn[k] = delta.head<3>().matrix() - omega * ((b.mean_tick - a.mean_tick) * t1);
    }
    const Vec3 turn_med = median3(turn);
    m.dev.resize(nb);
    m.dir.resize(nb + 1);
    for (std::size_t k = 0; k <= nb; ++k) m.dir[k] = force[k].normalized();
    m.turn_a.resize(nb);
    m.tilt_a.resize(nb);
    m.force_a.resize(nb);
    std::vector<double> force_abs(nb);
    for (std::size_t k = 0; k < nb; ++k) {
        m.dev[k] = turn[k] - turn_med;
        m.turn_a[k] = m.dev[k].norm() * kArcsec;
        m.tilt_a[k] = angle_between(force[k], force[k + 1]) * kArcsec;
        m.force_a[k] = force[k + 1].norm() - force[k].norm();
        force_abs[k] = std::abs(m.force_a[k]);
    }
    m.turn_median = median(m.turn_a);
    m.tilt_median = median(m.tilt_a);
    m.force_median = median(force_abs);
    m.turn_warn = std::max(th.turn_floor_arcsec, th.motion_factor * m.turn_median);
    m.tilt_warn = std::max(th.tilt_floor_arcsec, th.motion_factor * m.tilt_median);
    m.force_warn = std::max(th.force_floor_mps2, th.motion_factor * m.force_median);
    m.turn_refuse = std::max(th.turn_refuse_arcsec, th.motion_refuse_factor * m.turn_median);
    m.tilt_refuse = std::max(th.tilt_refuse_arcsec, th.motion_refuse_factor * m.tilt_median);
    m.force_refuse = std::max(th.force_refuse_mps2, th.motion_refuse_factor * m.force_median);
    return m;
}

/// How many windows from the first are complete (all but a last, shorter one).
std::size_t complete_windows(const std::vector<Window>& w, long per_window) {
    std::size_t full = 0;
    while (full < w.size() && w[full].ticks == per_window) ++full;
    return full;
}

/// The full windows' mean rate: (end - start of the range) / its length.
Vec3 range_rate(const std::vector<Window>& w, std::size_t k0, std::size_t k1, double t1) {
    const Array6 start = k0 == 0 ? Array6::Zero().eval() : w[k0 - 1].end_cumulative;
    long ticks = 0;
    for (std::size_t k = k0; k < k1; ++k) ticks += w[k].ticks;
    return (w[k1 - 1].end_cumulative - start).head<3>().matrix() /
           (static_cast<double>(ticks) * t1);
}

}  // namespace

const char* severity_name(Severity s) {
    switch (s) {
        case Severity::warning:
            return "warning";
        case Severity::refusal:
            return "refusal";
        case Severity::note:
            break;
    }
    return "note";
}

bool LogCheckResult::refused() const {
    return std::any_of(findings.begin(), findings.end(),
                       [](const LogFinding& f) { return f.severity == Severity::refusal; });
}

const LogFinding* LogCheckResult::worst_refusal() const {
    const LogFinding* best = nullptr;
    for (const LogFinding& f : findings)
        if (f.severity == Severity::refusal &&
            (best == nullptr || Findings::ratio(f) > Findings::ratio(*best)))
            best = &f;
    return best;
}

// --- streaming ----------------------------------------------------------------------------------

LogChecker::LogChecker(const AlignmentConfig& config, LogCheckThresholds th,
                       std::optional<ExpectedMeans> expected)
    : config_(config), th_(th), expected_(expected) {
    per_window_ = std::max(1L, std::lround(th_.window_s / config_.timing.sample_period_s));
    const double pulse[2] = {config_.pulses.gyro_rad, config_.pulses.accel_mps};
    for (int c = 0; c < 6; ++c) {
        const double q = pulse[c / 3];
        whole_[static_cast<std::size_t>(c)] = q > 0.0 && std::isfinite(q);
        per_pulse_[c] = whole_[static_cast<std::size_t>(c)] ? 1.0 / q : 0.0;
        pulses_open_ = pulses_open_ || whole_[static_cast<std::size_t>(c)];
    }
    // the rigid-body test's segments: a fraction of the disturbance's (3) lowest period, about
    // 25 blocks of whole rows (at least one row, at least 5 blocks; 20 ms at 1 kHz), the blocks
    // restarting with each window; with a scenario's means the test is not judged, and a block
    // is the window (nothing summed per block)
    const double t1 = config_.timing.sample_period_s;
    const double segment_s = std::clamp(
        th_.rigid_segment_periods / config_.kalman.disturbance_min_frequency_hz, 0.05, 10.0);
    per_block_ = std::max(1L, std::lround(segment_s / 25.0 / t1));
    segment_blocks_ = std::max(5L, std::lround(segment_s / (static_cast<double>(per_block_) * t1)));
    if (expected_) per_block_ = per_window_;
    basis_.assign(static_cast<std::size_t>(3 * segment_blocks_), 0.0);
    // Gram-Schmidt on 1, j, j² over the segment's blocks j (centred: well conditioned)
    const auto n = static_cast<std::size_t>(segment_blocks_);
    const double c = 0.5 * static_cast<double>(segment_blocks_ - 1);
    for (std::size_t k = 0; k < 3; ++k) {
        for (std::size_t j = 0; j < n; ++j)
            basis_[3 * j + k] = std::pow(static_cast<double>(j) - c, static_cast<double>(k));
        for (std::size_t l = 0; l < k; ++l) {
            double dot = 0.0;
            for (std::size_t j = 0; j < n; ++j) dot += basis_[3 * j + k] * basis_[3 * j + l];
            for (std::size_t j = 0; j < n; ++j) basis_[3 * j + k] -= dot * basis_[3 * j + l];
        }
        double norm = 0.0;
        for (std::size_t j = 0; j < n; ++j) norm += basis_[3 * j + k] * basis_[3 * j + k];
        for (std::size_t j = 0; j < n; ++j) basis_[3 * j + k] /= std::sqrt(norm);
    }
}

void LogChecker::close_block() noexcept {
    const double t1 = config_.timing.sample_period_s;
    const auto ticks = static_cast<double>(in_window_ - block_first_);
    Array6 z;
    z.head<3>() = 0.5 * (last_ + block_start_).head<3>();
    z.tail<3>() = (last_ - block_start_).tail<3>() / (ticks * t1);
    block_start_ = last_;
    block_first_ = in_window_;
    block_end_ = std::min(in_window_ + per_block_, per_window_);
    if (expected_) return;   // the rigid test is not judged
    if (skip_blocks_ > 0) {  // the gap after a segment
        --skip_blocks_;
        return;
    }
    if (in_segment_ == 0) segment_ref_ = z;
    z -= segment_ref_;
    const double* q = &basis_[static_cast<std::size_t>(3 * in_segment_)];
    segment_proj_ += z.matrix() * Eigen::RowVector3d(q[0], q[1], q[2]);
    segment_cross_ += z.head<3>().matrix().dot(z.tail<3>().matrix());
    segment_turn_sq_ += z.head<3>().matrix().squaredNorm();
    if (++in_segment_ == segment_blocks_) close_segment();
}

/// The segment's sums less their parts along its polynomials: the detrended turns θ̃ and
/// specific forces f̃, Σ θ̃·f̃ and Σ |θ̃|².
void LogChecker::close_segment() noexcept {
    const double cross =
        segment_cross_ -
        segment_proj_.topRows<3>().cwiseProduct(segment_proj_.bottomRows<3>()).sum();
    const double turn_sq = segment_turn_sq_ - segment_proj_.topRows<3>().squaredNorm();
    cross_sum_ += cross;
    cross_sq_ += cross * cross;
    turn_sq_ += turn_sq;
    ++segments_;
    segment_proj_.setZero();
    segment_cross_ = segment_turn_sq_ = 0.0;
    in_segment_ = 0;
    // a gap of 0-12 blocks before the next segment, in the order 0, 5, 10, 2, ...: a vibration
    // of the sensors' own at a frequency commensurate with the segments (the seed's (3) at 3 Hz
    // is 1.5 periods of a 0.5 s segment) would start every segment at the same phase, and its
    // angle times its acceleration, zero over all phases, would not be zero in every segment
    skip_blocks_ = (5 * segments_) % 13;
}

/// The tick n_ - 2 against its neighbours: deviation |x − (x₋₁ + x₊₁)/2|, its neighbours' own
/// steps |x₋₁ − x₋₂| and |x₊₂ − x₊₁|; an isolated deviation (10 times the larger step) is kept
/// when it is the channel's largest so far.
void LogChecker::track_glitches(const Array6& x, double log_time_s) noexcept {
    const auto slot = [](long k) { return static_cast<std::size_t>(k % 5); };
    if (n_ >= 2) abs_step_sum_ += (x - recent_[slot(n_ - 1)]).abs();
    recent_[slot(n_)] = x;
    recent_time_[slot(n_)] = log_time_s;
    if (n_ < 5) return;
    const Array6& a2 = recent_[slot(n_ - 4)];
    const Array6& a1 = recent_[slot(n_ - 3)];
    const Array6& m = recent_[slot(n_ - 2)];
    const Array6& b1 = recent_[slot(n_ - 1)];
    const Array6 dev = (m - 0.5 * (a1 + b1)).abs();
    const Array6 quiet = (a1 - a2).abs().max((x - b1).abs());
    for (std::size_t c = 0; c < 6; ++c) {
        const int i = static_cast<int>(c);
        if (!(dev[i] > 10.0 * quiet[i]) || !(dev[i] > isolated_dev_[c])) continue;
        isolated_dev_[c] = dev[i];
        LogGlitch& g = isolated_[c];
        g.channel = i;
        g.tick = n_ - 2;
        g.log_time_s = recent_time_[slot(n_ - 2)];
        g.value = m[i];
        g.before = a1[i];
        g.after = b1[i];
    }
}

/// Each channel's increment in pulses: while whole (within 1e-3 of a pulse: the cumulative
/// reading's rounding is below 1e-5 of a pulse up to 1e9 pulses), the divisor of all of them.
/// A channel is done when it reads a fraction of a pulse or its divisor reaches 1.
void LogChecker::track_pulses(const Array6& increment) noexcept {
    bool open = false;
    for (std::size_t c = 0; c < 6; ++c) {
        if (!whole_[c] || divisor_[c] == 1) continue;
        const int i = static_cast<int>(c);
        const double n = increment[i] * per_pulse_[i];
        const double k = std::nearbyint(n);
        if (!(std::abs(n - k) <= 1e-3) || !(std::abs(k) < 4e15)) {
            whole_[c] = false;
            continue;
        }
        if (k != 0.0) {
            ++nonzero_[c];
            divisor_[c] = std::gcd(divisor_[c], static_cast<long long>(std::abs(k)));
        }
        open = open || divisor_[c] != 1;
    }
    pulses_open_ = open;
}

/// Each channel whose jump passes the open window's largest: the window's largest, and the
/// record's with its tick, times and increments when it passes that too.
void LogChecker::note_jump(const Array6& increment, double log_time_s) noexcept {
    const Array6 jump = (increment - last_increment_).abs();
    for (std::size_t c = 0; c < 6; ++c) {
        const int i = static_cast<int>(c);
        if (!(jump[i] > window_jump_[i])) continue;
        window_jump_[i] = jump[i];
        Jump& w = worst_jump_[c];
        if (!(jump[i] > w.size)) continue;
        w.tick = n_ + 1;  // the row being added
        w.log_time_s = log_time_s;
        w.before_log_time_s = last_log_time_;
        w.before = last_increment_[i];
        w.value = increment[i];
        w.size = jump[i];
    }
}

// inlined in both paths of add(): the common row's stay in registers
[[gnu::always_inline]] inline void LogChecker::advance(const Array6& cumulative,
                                                       const Array6& increment,
                                                       double log_time_s) noexcept {
    sum_ += cumulative - window_base_;  // relative to the reading before the window: small
    last_ = cumulative;                 // numbers, no loss of digits
    last_increment_ = increment;
    ++n_;
    ++in_window_;
    last_log_time_ = log_time_s;
}

void LogChecker::add(const Array6& cumulative, double log_time_s) {
    // the common row (no pulses to track, no glitch search, inside a window, no channel jumping
    // beyond the window's largest so far) without a call, in registers
    if (!(pulses_open_ || glitches_on_) && in_window_ > 0 && in_window_ + 1 < block_end_)
        [[likely]] {
        const Array6 cum = cumulative;  // read once: the stores cannot change it
        const Array6 increment = cum - last_;
        if (!(((increment - last_increment_).abs() - window_jump_).maxCoeff() > 0.0)) [[likely]] {
            advance(cum, increment, log_time_s);
            return;
        }
    }
    add_row(cumulative, log_time_s);
}

void LogChecker::add_row(const Array6& cumulative, double log_time_s) {
    const Array6 increment = cumulative - last_;  // the row's readings
    if (in_window_ == 0) {
        sum_.setZero();
        window_start_time_ = log_time_s;
        block_first_ = 0;
        block_end_ = std::min(per_block_, per_window_);
        if (n_ == 0) {
            first_log_time_ = log_time_s;
            last_increment_ = increment;  // no jump into the first tick
        }
    }
    // a spike row (one corrupt tick, or a shock): each channel's change of its increment from
    // the last tick; a new largest of the window comes a few times per window
    if (((increment - last_increment_).abs() - window_jump_).maxCoeff() > 0.0)
        note_jump(increment, log_time_s);
    advance(cumulative, increment, log_time_s);
    if (pulses_open_) track_pulses(last_increment_);
    if (glitches_on_) track_glitches(last_increment_, log_time_s);
    if (in_window_ == block_end_) close_block();
    if (in_window_ == per_window_) close_window();
}

LogChecker::Window LogChecker::open_window() const {
    Window w;
    w.max_jump = window_jump_;
    const Array6 base = windows_.empty() ? Array6::Zero().eval() : windows_.back().end_cumulative;
    w.mean_cumulative = base + sum_ / static_cast<double>(in_window_);
    // the window's ticks n_ - in_window_ + 1 ... n_: their sum exactly, as a per-row sum gave it
    const long long tick_sum = (2LL * n_ - in_window_ + 1) * in_window_ / 2;
    w.mean_tick = static_cast<double>(tick_sum) / static_cast<double>(in_window_);
    w.end_cumulative = last_;
    w.start_log_time_s = window_start_time_;
    w.end_log_time_s = last_log_time_;
    w.ticks = in_window_;
    return w;
}

void LogChecker::close_window() {
    windows_.push_back(open_window());
    windows_.back().mean_abs_step = abs_step_sum_ / static_cast<double>(in_window_);
    abs_step_sum_.setZero();
    window_jump_.setZero();
    in_window_ = 0;
    if (windows_.size() == kMaxWindows) merge_windows();
    window_base_ = windows_.back().end_cumulative;
}

void LogChecker::merge_windows() {  // neighbours in pairs: half as many windows, twice as long
    std::size_t j = 0;
    for (std::size_t k = 0; k + 1 < windows_.size(); k += 2, ++j) {
        const Window& a = windows_[k];
        const Window& b = windows_[k + 1];
        const double na = static_cast<double>(a.ticks), nb = static_cast<double>(b.ticks);
        Window m = b;
        m.mean_cumulative = (a.mean_cumulative * na + b.mean_cumulative * nb) / (na + nb);
        m.mean_tick = (a.mean_tick * na + b.mean_tick * nb) / (na + nb);
        m.mean_abs_step = (a.mean_abs_step * na + b.mean_abs_step * nb) / (na + nb);
        m.max_jump = a.max_jump.max(b.max_jump);
        m.start_log_time_s = a.start_log_time_s;
        m.ticks = a.ticks + b.ticks;
        windows_[j] = m;
    }
    windows_.resize(j);
    per_window_ *= 2;
}

// --- the whole record ---------------------------------------------------------------------------

namespace {

/// The site as the configuration gave it: "<latitude> = 45" or
/// "<geodetic latitude> = 34.246, <height> = 380: geocentric 34.068 deg" (names: th.names).
std::string site_key(const AlignmentConfig& c, const LogCheckNames& n) {
    if (!c.geodetic_site) return n.latitude + " = " + num("%.6g", rad_to_deg(c.latitude_rad));
    return n.geodetic_latitude + " = " + num("%.8g", rad_to_deg(c.geodetic_latitude_rad)) + ", " +
           n.height + " = " + num("%.6g", c.height_m) + ": geocentric " +
           num("%.6g", rad_to_deg(c.latitude_rad)) + " deg";
}

/// The record's own uncertainty of the means, from the windows' integrals less the mean times
/// their length, ι_k (k = 1..N): their sum is the error of the mean times the duration. Each is
/// taken as a random walk's independent step w_k plus the change b_k - b_(k-1) of a bounded
/// motion (an oscillation, a sway: the angle or velocity returns). Then Σ ι_k² estimates
/// N σ_w² + 2 N σ_b², Σ ι_k ι_(k-1) estimates -(N - 1) σ_b², and the sum's variance is
/// N σ_w² + 2 σ_b²: a random walk keeps its root sum of squares, a bounded motion whose window
/// means are independent or alternate counts once (its change from start to end), not once per
/// window; one correlated from window to window is partly counted as a random walk, the
/// conservative side (a harmonic at 0.27 Hz: 0.62 of the root sum of squares; the seed's at 0.25 Hz
/// on 600 s: 0.015 instead of 0.084 m/s^2, 0.023 instead of 0.128 deg/h; 90" of wind at 0.05 Hz:
/// 0.91 instead of 2.71 deg/h; a gyro's random walk of 0.05 deg/sqrt(h): 0.221, was 0.230). Never
/// below the largest single integral.
/// LogUncertainty.ARandomWalkKeepsItsSpreadABoundedMotionCountsOnce
void mean_uncertainty(const std::vector<Window>& w, const Array6& last, long open_ticks, double t1,
                      LogCheckResult& r) {
    const Vec3& omega = r.mean_rate_radps;
    const Vec3& f = r.mean_specific_force_mps2;
    double max_g = 0.0, max_a = 0.0;
    Array6 start = Array6::Zero(), previous = Array6::Zero();
    Array6 s0 = Array6::Zero(), s1 = Array6::Zero();  // Σ ι_k², Σ ι_k ι_(k-1), per channel
    long n = 0;
    const auto integral = [&](const Array6& end, long ticks) {
        const double len = static_cast<double>(ticks) * t1;
        Array6 x;
        x.head<3>() = (end - start).head<3>() - omega.array() * len;
        x.tail<3>() = (end - start).tail<3>() - f.array() * len;
        max_g = std::max(max_g, x.head<3>().matrix().norm());
        max_a = std::max(max_a, x.tail<3>().matrix().norm());
        s0 += x.square();
        if (n > 0) s1 += x * previous;
        previous = x;
        ++n;
        start = end;
    };
    for (const Window& x : w) integral(x.end_cumulative, x.ticks);
    if (open_ticks > 0) integral(last, open_ticks);
    const double lags = static_cast<double>(std::max(n - 1, 1L));
    const Array6 bounded = (-s1 / lags).max(0.0);  // σ_b² per channel
    const Array6 walk = (s0 - 2.0 * static_cast<double>(n) * bounded).max(0.0);  // N σ_w²
    const Array6 spread = walk + 2.0 * bounded;
    r.rate_uncertainty_radps = std::max(max_g, std::sqrt(spread.head<3>().sum())) / r.duration_s;
    r.specific_force_uncertainty_mps2 =
        std::max(max_a, std::sqrt(spread.tail<3>().sum())) / r.duration_s;
}

void check_gravity(const AlignmentConfig& c, const LogCheckThresholds& th, LogCheckResult& r,
                   Findings& out) {
    const double dg = r.specific_force_norm_mps2 - r.site_g_mps2;
    const double excess = std::abs(dg) - r.specific_force_uncertainty_mps2;
    const std::string what =
        "mean specific force |f| = " + num("%.6f", r.specific_force_norm_mps2) +
        " m/s^2, the site's g = " + num("%.6f", r.site_g_mps2) + " m/s^2 (" +
        site_key(c, th.names) + "): off by " + num("%+.4f", dg) + " m/s^2 (record uncertainty " +
        num("%.2g", r.specific_force_uncertainty_mps2) + ")";
    if (excess > th.gravity_refuse_mps2)
        out.add(Severity::refusal, "gravity",
                what + ", beyond " + num("%g", th.gravity_refuse_mps2) +
                    " m/s^2: not a static pad, accelerometers in other units or other pulse "
                    "weights (" +
                    th.names.accel_pulse + ")",
                dg, th.gravity_refuse_mps2);
    else if (excess > th.gravity_warn_mps2)
        out.add(Severity::warning, "gravity",
                what + ", beyond " + num("%g", th.gravity_warn_mps2) +
                    " m/s^2: more than an accelerometer bias; is the pad static?",
                dg, th.gravity_warn_mps2);
}

/// The seed's frames need body y1 up: (17) takes β_x = atan2(−a_z1, a_y1), β_z = atan2(a_x1 cos
/// β_x, a_y1), which for a_y1 < 0 (y1 down) gives an attitude 180° off, and near |β| = 90° (y1
/// horizontal) a gimbal lock, with no sign of either. The envelope is |α_x|, |α_z| < 80°; a record
/// whose tilts (17) of the mean specific force pass mounting_deg is refused whatever --force
/// says: the attitude would contradict the record's own gravity.
void check_mounting(const LogCheckThresholds& th, LogCheckResult& r, Findings& out) {
    const double f = r.specific_force_norm_mps2;
    if (!(f > 0.0)) return;
    const Vec3 u = r.mean_specific_force_mps2 / f;
    const double from_y1_deg = rad_to_deg(std::acos(std::clamp(u.y(), -1.0, 1.0)));
    const double beta_x = std::atan2(-u.z(), u.y());
    const double beta_z = std::atan2(u.x() * std::cos(beta_x), u.y());
    const double tilt_deg = rad_to_deg(std::max(std::abs(beta_x), std::abs(beta_z)));
    r.y1_from_up_deg = from_y1_deg;
    if (!(tilt_deg > th.mounting_deg)) return;
    int axis = 0;
    for (int i = 1; i < 3; ++i)
        if (std::abs(u[i]) > std::abs(u[axis])) axis = i;
    const char* names[3] = {"x1", "y1", "z1"};
    out.add(Severity::refusal, "mounting",
            "the mean specific force (" + num("%.4g", f) + " m/s^2, up) is along body " +
                (u[axis] < 0.0 ? "-" : "+") + names[axis] + "; body y1 reads " +
                num("%+.4g", r.mean_specific_force_mps2.y()) + " m/s^2 of it, " +
                num("%.1f", from_y1_deg) + " deg from up, tilts (17) beta_x = " +
                num("%.1f", rad_to_deg(beta_x)) + ", beta_z = " + num("%.1f", rad_to_deg(beta_z)) +
                " deg (the seed's frames need y1 up, both tilts within " +
                num("%g", th.mounting_deg) +
                " deg, else the attitude is upside down or in gimbal lock)",
            tilt_deg, th.mounting_deg);
}

/// The log's own time stamps against T1: a time base off by a fraction scales every mean by it
/// (a 0.5 % clock gives a 0.5 % Earth rate and g, which no static check can tell from the site).
void check_time_base(double first_s, double last_s, long n, double t1, const LogCheckThresholds& th,
                     LogCheckResult& r, Findings& out) {
    if (n < 2 || !std::isfinite(first_s) || !std::isfinite(last_s)) return;
    const double step = (last_s - first_s) / static_cast<double>(n - 1);
    const double rel = step / t1 - 1.0;
    r.mean_step_s = step;
    if (!(std::abs(rel) > th.time_base_rel)) return;
    out.add(
        Severity::refusal, "time_base",
        "the time stamps step by " + num("%.9g", step) + " s on average over " + std::to_string(n) +
            " rows, " + th.names.t1 + " is " + num("%.9g", t1) + " s: off by " +
            num("%+.3f", 100.0 * rel) + " % (allowed " + num("%g", 100.0 * th.time_base_rel) +
            " %); a wrong time base scales every mean (set " + th.names.t1 + " to the log's rate)",
        rel, th.time_base_rel);
}

/// A triad whose channels are quantized differently: every reading of one a whole multiple of
/// k >= 2 pulses, another reading single pulses. The three channels of a triad share their pulse
/// weight (gyro.quantum_arcsec, accel.quantum_mps): such a channel was scaled by k (a unit or
/// scale error of its column), which a static record shows nowhere else when the channel carries
/// little of g or Ω (a doubled horizontal accelerometer doubles a tilt of 0.4 deg; |f| moves by
/// 1e-4 g). A triad quantized alike by k is only coarser than its pulse weight: not judged.
void check_quantization(const LogCheckThresholds& th, const std::array<long, 6>& nonzero,
                        LogCheckResult& r, Findings& out) {
    const char* axes[3] = {"x1", "y1", "z1"};
    for (int t = 0; t < 2; ++t) {
        int single = -1;
        for (int i = 0; i < 3; ++i)
            if (r.whole_pulses[static_cast<std::size_t>(3 * t + i)] &&
                r.pulse_divisor[static_cast<std::size_t>(3 * t + i)] == 1)
                single = i;
        if (single < 0) continue;
        for (int i = 0; i < 3; ++i) {
            const auto c = static_cast<std::size_t>(3 * t + i);
            const long long k = r.pulse_divisor[c];
            if (!r.whole_pulses[c] || k < 2 || nonzero[c] < th.quantization_readings) continue;
            const std::string sensor = t == 0 ? "gyro" : "accelerometer";
            out.add(Severity::refusal, "quantization",
                    "every one of the " + std::to_string(nonzero[c]) + " non-zero readings of " +
                        sensor + " " + axes[i] + " (body axes) is a whole multiple of " +
                        std::to_string(k) + " pulses, while " + sensor + " " + axes[single] +
                        " reads single pulses: the " + axes[i] + " channel is scaled by " +
                        std::to_string(k) +
                        " (a unit or scale error of its column); expected the same pulse weight "
                        "on the three axes of a triad",
                    static_cast<double>(k), 1.0);
        }
    }
}

/// Which tick of a jump is the odd one: the one farther from the channel's mean increment (a
/// spike row's jump in and its jump out are alike; a step's two ticks are both right).
struct SpikeRow {
    long tick = 0;
    double log_time_s = 0.0, reading = 0.0, neighbour = 0.0;
    bool before_is_odd = false;  ///< the row before the jump's tick is the spike
};

SpikeRow spike_row(const LogChecker::Jump& j, double mean_increment) {
    SpikeRow r;
    r.before_is_odd = std::abs(j.before - mean_increment) > std::abs(j.value - mean_increment);
    r.tick = r.before_is_odd ? j.tick - 1 : j.tick;
    r.log_time_s = r.before_is_odd ? j.before_log_time_s : j.log_time_s;
    r.reading = r.before_is_odd ? j.before : j.value;
    r.neighbour = r.before_is_odd ? j.value : j.before;
    return r;
}

/// How far a channel's jump is allowed: `factor` x `typical` (the channel's typical largest per
/// window), at least 20 pulses: `limit`.
struct SpikeLimit {
    double typical = 0.0, factor = 0.0, limit = 0.0;
};

/// The refusal of channel `c`'s largest jump `j` at its odd row, in the window of the log's time.
void add_spike(Findings& out, int c, const LogChecker::Jump& j, const SpikeRow& row,
               const SpikeLimit& lim, std::pair<double, double> window, double t1) {
    const double typical = lim.typical;
    const bool gyro = c < 3;
    const double unit = gyro ? rad_to_deg(1.0) * 3600.0 : 1.0;
    const char* u = gyro ? " arcsec" : " m/s";
    const char* axes[3] = {"x1", "y1", "z1"};
    LogFinding* x = out.add(
        Severity::refusal, "spike",
        std::string("a spike: the ") + (gyro ? "gyros'" : "accelerometers'") + " increment on " +
            axes[c % 3] + " jumps by " + num("%.4g", j.size * unit) + u +
            " from one tick to the next, " + num("%.0f", j.size / std::max(typical, 1e-300)) +
            " x the channel's typical largest jump per window (" + num("%.3g", typical * unit) + u +
            "), above " + num("%.3g", lim.limit * unit) + u + " (max of " + num("%g", lim.factor) +
            " x typical and 20 pulses): row " + std::to_string(row.tick) +
            " of the record (log time " + num("%.3f", row.log_time_s) +
            " s, in the window at log time " + num("%.3f", window.first) + "-" +
            num("%.3f", window.second) + " s) reads " + num("%.4g", row.reading * unit) + u +
            ", the row " + (row.before_is_odd ? "after " : "before ") +
            num("%.4g", row.neighbour * unit) + u + ": a corrupt row or a shock, not a static pad",
        j.size, lim.limit);
    x->t_s = static_cast<double>(row.tick) * t1;
    x->log_time_s = row.log_time_s;
}

/// Spike rows, on each of the six channels: the record's largest change of a channel's increment
/// from one tick to the next against the channel's typical largest per window (the median over
/// the judged windows), at least 20 pulses. A pad's vibration, sway and disturbance change the
/// increments smoothly (the seed's (3) by 5e-6 m/s and 2e-8 rad per tick, below a pulse); a
/// corrupt row steps them. The motion checks compare window means, whose thresholds a strong
/// disturbance raises: in the seed's record 12.6 m/s in one accelerometer tick moved the pitch by
/// 24', and 1e-4 rad in one gyro x1 tick the heading by 20' (a turn of 20.6", warned), with exit 0
/// (issue 21). `window_of(tick)`: the log's times of the window holding the tick.
template <class WindowOf>
void check_spikes(const std::vector<Window>& w, std::size_t judged,
                  const std::array<LogChecker::Jump, 6>& worst, const Array6& mean_increment,
                  const AlignmentConfig& config, const LogCheckThresholds& th, WindowOf&& window_of,
                  Findings& out) {
    if (judged < 3) return;
    std::vector<double> v(judged);
    for (int c = 0; c < 6; ++c) {
        for (std::size_t k = 0; k < judged; ++k) v[k] = w[k].max_jump[c];
        const double typical = median(v);
        const double pulse = c < 3 ? config.pulses.gyro_rad : config.pulses.accel_mps;
        const double limit = std::max(th.jump_factor * typical, 20.0 * pulse);
        const LogChecker::Jump& j = worst[static_cast<std::size_t>(c)];
        if (!(limit > 0.0) || !(j.size > limit)) continue;
        const SpikeRow row = spike_row(j, mean_increment[c]);
        add_spike(out, c, j, row, {typical, th.jump_factor, limit}, window_of(row.tick),
                  config.timing.sample_period_s);
    }
}

void check_earth_rate(const LogCheckThresholds& th, LogCheckResult& r, Findings& out) {
    const double rel = r.rate_norm_radps / r.earth_rate_radps - 1.0;
    const double rel_u = r.rate_uncertainty_radps / r.earth_rate_radps;
    r.latitude_conclusive = std::abs(rel) + rel_u <= th.earth_rate_rel;
    if (std::abs(rel) - rel_u > th.earth_rate_rel)
        out.add(Severity::refusal, "earth_rate",
                "mean rate |omega| = " + num("%.4f", radps_to_degph(r.rate_norm_radps)) +
                    " deg/h, the Earth rate is " + num("%.4f", radps_to_degph(r.earth_rate_radps)) +
                    " deg/h: off by " + num("%+.1f", 100.0 * rel) + " % (beyond " +
                    num("%g", 100.0 * th.earth_rate_rel) +
                    " %): not a static pad, gyros in other units (degrees logged as radians?) or "
                    "other pulse weights (" +
                    th.names.gyro_pulse + ")",
                rel, th.earth_rate_rel);
}

void check_latitude(const AlignmentConfig& c, const LogCheckThresholds& th, LogCheckResult& r,
                    Findings& out) {
    const Vec3& omega = r.mean_rate_radps;
    const Vec3& f = r.mean_specific_force_mps2;
    if (!(r.rate_norm_radps > 0.0 && r.specific_force_norm_mps2 > 0.0)) return;
    const double s =
        std::clamp(omega.dot(f) / (r.rate_norm_radps * r.specific_force_norm_mps2), -1.0, 1.0);
    const double geodetic = std::asin(s);
    double phi = geodetic;  // geocentric: φ + 0.5 e² sin 2φ = geodetic
    for (int i = 0; i < 6; ++i)
        phi = geodetic - 0.5 * c.earth.eccentricity_sq * std::sin(2.0 * phi);
    r.latitude_measured_rad = phi;
    r.latitude_uncertainty_rad = r.rate_uncertainty_radps / r.rate_norm_radps +
                                 r.specific_force_uncertainty_mps2 / r.specific_force_norm_mps2;
    const double dl = rad_to_deg(phi - c.latitude_rad);
    const double excess = std::abs(dl) - rad_to_deg(r.latitude_uncertainty_rad);
    const std::string lat =
        "the Earth rate the gyros measure gives latitude " + num("%.3f", rad_to_deg(phi)) +
        " deg (geocentric, from sin(lat) = (omega.f)/(|omega||f|)), the configuration's " +
        site_key(c, th.names) + ": off by " + num("%+.3f", dl) + " deg";
    if (r.latitude_conclusive && excess > th.latitude_refuse_deg)
        out.add(Severity::refusal, "latitude",
                lat + ", beyond " + num("%g", th.latitude_refuse_deg) +
                    " deg: the log is not of a static pad at this latitude",
                dl, th.latitude_refuse_deg);
    else if (excess > th.latitude_warn_deg)
        out.add(
            Severity::warning, "latitude",
            lat + ", beyond " + num("%g", th.latitude_warn_deg) + " deg" +
                (r.latitude_conclusive ? "" : " (not conclusive: |omega| is not the Earth rate)"),
            dl, th.latitude_warn_deg);
}

/// A simulation scenario's log: its means against the static model's, within the record's own
/// uncertainty and a pulse over the record (the quantization of the mean).
void check_expected(const ExpectedMeans& x, const AlignmentConfig& c, LogCheckResult& r,
                    Findings& out) {
    const double d = r.duration_s;
    const double tol_f = 3.0 * r.specific_force_uncertainty_mps2 + 2.0 * c.pulses.accel_mps / d +
                         x.specific_force_allowance_mps2;
    const double tol_w =
        3.0 * r.rate_uncertainty_radps + 2.0 * c.pulses.gyro_rad / d + x.rate_allowance_radps;
    const double df = (r.mean_specific_force_mps2 - x.specific_force_mps2).norm();
    const double dw = (r.mean_rate_radps - x.rate_radps).norm();
    const auto v3 = [](const Vec3& v, double s, const char* f) {
        return "(" + num(f, v.x() * s) + ", " + num(f, v.y() * s) + ", " + num(f, v.z() * s) + ")";
    };
    if (df > tol_f)
        out.add(Severity::refusal, "scenario",
                "mean specific force " + v3(r.mean_specific_force_mps2, 1.0, "%.6f") +
                    " m/s^2 (body axes), the scenario's sensors give a_1^c = " +
                    v3(x.specific_force_mps2, 1.0, "%.6f") + ": off by " + num("%.3g", df) +
                    " m/s^2, beyond " + num("%.2g", tol_f) +
                    " (3 x the record's uncertainty + 2 pulses): the log is not of this "
                    "scenario's sensors and attitude (an axis swapped, negated or scaled?)",
                df, tol_f);
    if (dw > tol_w)
        out.add(Severity::refusal, "scenario",
                "mean rate " + v3(r.mean_rate_radps, 1.0 / kRadpsPerDegph, "%.5f") +
                    " deg/h (body axes), the scenario's sensors give Omega_1^c = " +
                    v3(x.rate_radps, 1.0 / kRadpsPerDegph, "%.5f") + ": off by " +
                    num("%.3g", radps_to_degph(dw)) + " deg/h, beyond " +
                    num("%.2g", radps_to_degph(tol_w)) +
                    " (3 x the record's uncertainty + 2 pulses): the log is not of this "
                    "scenario's sensors and attitude (an axis swapped, negated or scaled?)",
                radps_to_degph(dw), radps_to_degph(tol_w));
}

/// A step at τ between boundaries k and k+1 shows as (1 - x/L) of it at k and x/L at k + 1
/// (x = τ - t_k): the neighbours' shares along the turn's axis locate it and add up to its size.
std::pair<double, double> locate_turn(const Motion& m, std::size_t k, double t_k, double L) {
    const std::size_t nb = m.boundaries();
    const Vec3 u = m.dev[k].normalized();
    const double dk = m.dev[k].dot(u);
    const double prev = k > 0 ? std::max(0.0, m.dev[k - 1].dot(u)) : 0.0;
    const double next = k + 1 < nb ? std::max(0.0, m.dev[k + 1].dot(u)) : 0.0;
    Vec3 total = m.dev[k];
    double t = t_k;
    if (next >= prev && next > 0.0) {
        t += L * next / (dk + next);
        total += m.dev[k + 1];
    } else if (prev > 0.0) {
        t -= L * prev / (dk + prev);
        total += m.dev[k - 1];
    }
    return {total.norm() * kArcsec, t};
}

/// Each run of boundaries above `warn` is one event, at its largest boundary; `report(k)`.
template <class Report>
void events(const std::vector<double>& v, double warn, Report&& report) {
    std::size_t k = 0;
    while (k < v.size()) {
        if (!(std::abs(v[k]) > warn)) {  // a NaN is no event
            ++k;
            continue;
        }
        std::size_t best = k;
        for (; k < v.size() && std::abs(v[k]) > warn; ++k)
            if (std::abs(v[k]) > std::abs(v[best])) best = k;
        report(best);
    }
}

/// How a motion event reads: "motion during the record: <what><value><unit><when><t> s (log time
/// <t> s), above <threshold><unit><note>".
struct MotionEventText {
    const char* code;    ///< "turn", "tilt", "force"
    const char* what;    ///< "a turn of ", "the specific force turns by ", ...
    const char* format;  ///< the value's printf format
    const char* unit;    ///< " arcsec", " m/s^2"
    const char* when;    ///< " at t = ", " around t = "
};

/// One motion event of `value` (a refusal when |value| > refuse, else a warning over warn) at
/// record time t, log time `log_t`; `note(refuse)` follows the threshold, and a refusal ends with
/// the advice to align a static stretch.
template <class Note>
void add_motion_event(Findings& out, const MotionEventText& e, double value, double warn,
                      double refuse_above, double t, double log_t, Note&& note) {
    const bool refuse = std::abs(value) > refuse_above;
    const double thr = refuse ? refuse_above : warn;
    LogFinding* x =
        out.add(refuse ? Severity::refusal : Severity::warning, e.code,
                std::string("motion during the record: ") + e.what + num(e.format, value) + e.unit +
                    e.when + num("%.1f", t) + " s (log time " + num("%.3f", log_t) + " s), above " +
                    num("%.3g", thr) + e.unit + note(refuse) +
                    (refuse ? "; align a static stretch: --window auto, or --from/--to" : ""),
                value, thr);
    x->t_s = t;
    x->log_time_s = log_t;
}

void motion_findings(const Motion& m, const std::vector<Window>& w, double L, double t1,
                     const LogCheckThresholds& th, Findings& out) {
    const auto at = [&](std::size_t k) { return static_cast<double>(k + 1) * L; };
    const auto log_time = [&](std::size_t k, double t) {
        return w[k].end_log_time_s + (t - at(k));
    };
    const auto none = [](bool) { return std::string(); };
    const auto turn_note = [&](bool refuse) {
        return " (max of " + num("%g", refuse ? th.turn_refuse_arcsec : th.turn_floor_arcsec) +
               " and " + num("%g", refuse ? th.motion_refuse_factor : th.motion_factor) +
               " x the record's median " + num("%.2g", m.turn_median) + "); the launcher moved";
    };
    events(m.turn_a, m.turn_warn, [&](std::size_t k) {
        const auto [size, t] = locate_turn(m, k, at(k), L);
        add_motion_event(out, {"turn", "a turn of ", "%.1f", " arcsec", " at t = "}, size,
                         m.turn_warn, m.turn_refuse, t, log_time(k, t), turn_note);
    });
    events(m.tilt_a, m.tilt_warn, [&](std::size_t k) {
        add_motion_event(
            out, {"tilt", "the specific force turns by ", "%.1f", " arcsec", " around t = "},
            m.tilt_a[k], m.tilt_warn, m.tilt_refuse, at(k), log_time(k, at(k)), none);
    });
    events(m.force_a, m.force_warn, [&](std::size_t k) {
        add_motion_event(
            out, {"force", "the specific force changes by ", "%+.4f", " m/s^2", " around t = "},
            m.force_a[k], m.force_warn, m.force_refuse, at(k), log_time(k, at(k)), none);
    });
    (void)t1;
}

/// Gyros against accelerometers: across each boundary the change of the direction u of the
/// windows' mean specific force against u × θ, θ the turn. A least-squares slope of 1 is a rigid
/// IMU with its triads in the same axes; a swapped, negated or scaled gyro or accelerometer axis
/// gives another slope when the record tilts enough to tell (the predicted tilts this many times
/// the residual).
void check_consistency(const Motion& m, const LogCheckThresholds& th, bool translate,
                       LogCheckResult& r, Findings& out) {
    double pp = 0.0, pm = 0.0, mm = 0.0;
    Eigen::Matrix3d turn_turn = Eigen::Matrix3d::Zero(), tilt_turn = Eigen::Matrix3d::Zero();
    const std::size_t nb = m.boundaries();
    for (std::size_t k = 0; k < nb; ++k) {
        const Vec3 measured = m.dir[k + 1] - m.dir[k];
        const Vec3 predicted = (0.5 * (m.dir[k] + m.dir[k + 1])).cross(m.dev[k]);
        pp += predicted.squaredNorm();
        pm += predicted.dot(measured);
        mm += measured.squaredNorm();
        turn_turn += m.dev[k] * m.dev[k].transpose();
        tilt_turn += measured * m.dev[k].transpose();
    }
    if (nb < 3 || !(pp > 0.0)) return;
    // the accelerometers' tilts explained by any linear map of the turns, against the tilts the
    // gyros predict: a rigid IMU, or one with swapped axes, shows all of them (in its own axes
    // or others); turns of the gyros' own noise none
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(turn_turn);
    Eigen::Matrix3d pinv = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i)
        if (eig.eigenvalues()[i] > 1e-12 * eig.eigenvalues()[2])
            pinv += eig.eigenvectors().col(i) * eig.eigenvectors().col(i).transpose() /
                    eig.eigenvalues()[i];
    const double explained = (tilt_turn * pinv * tilt_turn.transpose()).trace();
    r.consistency_seen = explained / pp;
    const double slope = pm / pp;
    const double residual = std::sqrt(std::max(0.0, mm - 2.0 * slope * pm + slope * slope * pp) /
                                      (3.0 * static_cast<double>(nb)));
    r.consistency_slope = slope;
    r.consistency_snr = residual > 0.0 ? std::sqrt(pp) / residual : 0.0;
    // the gyros' turns must be seen by the accelerometers in some axes: turns of the gyros' own
    // noise (a random walk) are not, and the slope of tilts on them says nothing of the axes
    r.consistency_conclusive =
        std::sqrt(pp) > th.consistency_snr * residual && r.consistency_seen > th.consistency_seen;
    if (r.consistency_conclusive && std::abs(slope - 1.0) > th.consistency_slope)
        out.add(translate ? Severity::warning : Severity::refusal, "consistency",
                "the accelerometers do not see the tilts the gyros measure: the direction of the "
                "specific force changes by " +
                    num("%.2f", slope) +
                    " x the turns' u x theta across the windows (1 for a rigid IMU; " +
                    num("%.1f", r.consistency_snr) + " x the residual): " +
                    (translate ? std::string("the sensors sit at a lever arm from the pivot, so "
                                             "their accelerations turn the specific force too "
                                             "(not refused)")
                               : std::string("a gyro or accelerometer axis swapped, negated or "
                                             "scaled, or the two triads logged in different axes")),
                slope - 1.0, th.consistency_slope);
}

/// The record's sums of the rigid-body test (LogChecker::close_segment).
struct RigidSums {
    double cross_sum = 0.0, cross_sq = 0.0, turn_sq = 0.0;
    long segments = 0;
};

/// Gyros against accelerometers at the sway's own frequencies: over short segments (the turns
/// and the specific force detrended by a quadratic, so the disturbance (3) and slow drifts drop
/// out), a rigid IMU's specific force changes by f × θ (the tilt) and by the accelerations of
/// a lever arm r, r × θ̈: both perpendicular to θ, or, for the second, adding up to r · (θ̇ × θ)
/// at the segments' ends only. So Σ θ̃ · f̃ is zero within its scatter for any rigid IMU, any
/// lever arm and any pivot; a gyro or accelerometer axis swapped or negated, or the two triads
/// in different axes, turns part of f × θ onto θ. The sum over its own standard error (the
/// segments' sums are independent) and over |f̄| Σ |θ̃|² (the size of the tilt it should be
/// perpendicular to): refused when both are beyond their thresholds, in a configuration without
/// truth. Its limit: a vibration of the sensors that is no rigid body's and keeps a phase to the
/// sway (the seed's (3) at the sway's own frequency, a simulation's artefact: the sum is then
/// 50-2,600 times the tilt's) is taken for an axis error.
void check_rigid(const RigidSums& s, const LogCheckThresholds& th, bool judged, LogCheckResult& r,
                 Findings& out) {
    r.rigid_segments = s.segments;
    if (s.segments < 20 || !(s.cross_sq > 0.0) || !(s.turn_sq > 0.0) ||
        !(r.specific_force_norm_mps2 > 0.0))
        return;
    r.rigid_z = s.cross_sum / std::sqrt(s.cross_sq);
    r.rigid_ratio = s.cross_sum / (r.specific_force_norm_mps2 * s.turn_sq);
    if (!judged || !(std::abs(r.rigid_z) > th.rigid_z && std::abs(r.rigid_ratio) > th.rigid_ratio))
        return;
    out.add(Severity::refusal, "rigid",
            "the accelerometers' tilts are not perpendicular to the gyros' turns, as those of a "
            "rigid IMU are at any lever arm: the specific force changes along the turns by " +
                num("%+.3f", r.rigid_ratio) + " x |f| times the turns (beyond " +
                num("%g", th.rigid_ratio) + "; " + num("%+.1f", r.rigid_z) +
                " standard errors over " + std::to_string(s.segments) +
                " segments): a gyro or accelerometer axis swapped or negated, or the two triads "
                "logged in different axes (or the sensors vibrate at the sway's frequency in a "
                "way no rigid body on a fixed pivot does)",
            r.rigid_ratio, th.rigid_ratio);
}

void record_motion(const Motion& m, const std::vector<Window>& w, double L, LogCheckResult& r) {
    r.turn_median_arcsec = m.turn_median;
    r.tilt_median_arcsec = m.tilt_median;
    r.force_median_mps2 = m.force_median;
    r.turn_threshold_arcsec = m.turn_warn;
    r.tilt_threshold_arcsec = m.tilt_warn;
    r.force_threshold_mps2 = m.force_warn;
    r.turn_refusal_arcsec = m.turn_refuse;
    r.tilt_refusal_arcsec = m.tilt_refuse;
    r.force_refusal_mps2 = m.force_refuse;
    r.samples.resize(m.boundaries());
    for (std::size_t k = 0; k < m.boundaries(); ++k) {
        MotionSample& s = r.samples[k];
        s.t_s = static_cast<double>(k + 1) * L;
        s.log_time_s = w[k].end_log_time_s;
        s.turn_arcsec = m.turn_a[k];
        s.tilt_arcsec = m.tilt_a[k];
        s.force_mps2 = m.force_a[k];
        if (s.turn_arcsec > r.largest_turn_arcsec) {
            r.largest_turn_arcsec = s.turn_arcsec;
            r.largest_turn_at_s = s.t_s;
        }
    }
}

/// The record's means against the site (gravity, Earth rate, latitude) and, when the site's
/// checks pass, against the scenario's; a record shorter than 2 windows only gets a note.
void check_physics(const AlignmentConfig& c, const LogCheckThresholds& th,
                   const std::optional<ExpectedMeans>& expected, LogCheckResult& r, Findings& out) {
    r.physics_checked = r.windows >= 2;
    if (!r.physics_checked) {
        out.add(
            Severity::note, "short_record",
            "the record is " + num("%.6g", r.duration_s) + " s long, shorter than 2 windows of " +
                num("%.6g", th.window_s) +
                " s: its means cannot be told from the sensors' oscillations, no physics checks",
            r.duration_s, 2.0 * th.window_s);
        return;
    }
    check_gravity(c, th, r, out);
    check_earth_rate(th, r, out);
    check_latitude(c, th, r, out);
    // the scenario's means follow from its site: judged when the site's checks pass (a wrong
    // latitude is named as such, not as a log of other sensors)
    if (expected && !r.refused()) check_expected(*expected, c, r, out);
}

/// Without a scenario's means only the consistency check can confirm that the gyros and the
/// accelerometers share axes (the rigid test refuses what it sees, but has blind spots; the
/// latitude moves by a degree or two for some swaps): when it cannot judge, a note says the
/// attitude rests on the configuration's axes.
void note_unconfirmed_axes(bool scenario_means, const LogCheckResult& r, Findings& out) {
    if (scenario_means || r.consistency_conclusive || !r.physics_checked) return;
    out.add(Severity::note, "axes",
            "the record's motion does not confirm that the gyros and accelerometers share axes "
            "(the consistency check needs tilts the accelerometers see: predicted tilts " +
                num("%.2g", r.consistency_snr) + " x the residual, " +
                num("%.2g", r.consistency_seen) +
                " of them seen); a swapped or negated column can pass every check of a still or "
                "disturbed record: the attitude rests on the configuration's axes",
            r.consistency_snr, 0.0);
}

/// The motion across the boundaries of the first `judged` windows of `w` (at least 3), and the
/// gyros against the accelerometers over them.
void judge_motion(const std::vector<Window>& w, std::size_t judged, const AlignmentConfig& c,
                  const LogCheckThresholds& th, const std::optional<ExpectedMeans>& expected,
                  LogCheckResult& r, Findings& out) {
    if (judged < 3) return;
    const double t1 = c.timing.sample_period_s;
    const Motion m = analyse_motion(w, 0, judged, r.mean_rate_radps, th, t1);
    record_motion(m, w, r.window_s, r);
    motion_findings(m, w, r.window_s, t1, th, out);
    // a lever arm (configured, or the scenario's sway about a pivot) moves the sensors
    const bool translate = (expected && expected->sensors_translate) ||
                           (c.lever_arm_known && c.lever_arm_m.norm() > 0.0);
    check_consistency(m, th, translate, r, out);
}

}  // namespace

LogCheckResult LogChecker::finish() const {
    LogCheckResult r;
    const double t1 = config_.timing.sample_period_s;
    r.ticks = n_;
    r.duration_s = static_cast<double>(n_) * t1;
    r.windows = static_cast<long>(windows_.size());
    r.window_s = static_cast<double>(per_window_) * t1;
    r.site_g_mps2 = config_.site().g_mps2;
    r.earth_rate_radps = config_.earth.omega_radps;
    r.latitude_site_rad = config_.latitude_rad;
    if (n_ == 0) return r;
    r.mean_rate_radps = last_.head<3>().matrix() / r.duration_s;
    r.mean_specific_force_mps2 = last_.tail<3>().matrix() / r.duration_s;
    r.rate_norm_radps = r.mean_rate_radps.norm();
    r.specific_force_norm_mps2 = r.mean_specific_force_mps2.norm();
    mean_uncertainty(windows_, last_, in_window_, t1, r);
    Findings out(r);
    check_mounting(th_, r, out);
    check_time_base(first_log_time_, last_log_time_, n_, t1, th_, r, out);
    r.pulse_divisor = divisor_;
    r.whole_pulses = whole_;
    check_quantization(th_, nonzero_, r, out);
    check_physics(config_, th_, expected_, r, out);
    const std::size_t full = complete_windows(windows_, per_window_);
    // the record's open tail too when it is at least half a window: a step there (a spike row
    // in the last seconds) moves the means as much as anywhere else
    std::vector<Window> with_tail;
    const bool tail = full == windows_.size() && 2 * in_window_ >= per_window_ && in_window_ > 0;
    if (tail) {
        with_tail.reserve(windows_.size() + 1);
        with_tail = windows_;
        with_tail.push_back(open_window());
    }
    const std::vector<Window>& w = tail ? with_tail : windows_;
    const std::size_t judged = tail ? full + 1 : full;
    const auto window_of = [&](long tick) {
        const auto k = static_cast<std::size_t>((tick - 1) / per_window_);
        if (k < windows_.size())
            return std::pair{windows_[k].start_log_time_s, windows_[k].end_log_time_s};
        return std::pair{window_start_time_, last_log_time_};
    };
    check_spikes(w, judged, worst_jump_, last_ / static_cast<double>(n_), config_, th_, window_of,
                 out);
    judge_motion(w, judged, config_, th_, expected_, r, out);
    // a simulation scenario's means (check_expected) see every axis error the rigid test sees,
    // and its sensors may carry the seed's (3), a vibration of no rigid body: judged without one
    check_rigid({cross_sum_, cross_sq_, turn_sq_, segments_}, th_, !expected_, r, out);
    note_unconfirmed_axes(expected_.has_value(), r, out);
    out.sort();
    return r;
}

// --- the longest static stretch (--window auto)
// ---------------------------------------------------

namespace {

/// The longest run of windows in [k0, k1) free of refused motion with [k0, k1)'s own medians,
/// judged again on itself until nothing inside is refused; [0, 0) when none is min_windows long.
std::pair<std::size_t, std::size_t> static_run(const std::vector<Window>& w, std::size_t k0,
                                               std::size_t k1, std::size_t min_windows,
                                               const LogCheckThresholds& th, double t1, int depth) {
    if (k1 - k0 < min_windows || depth > 64) return {0, 0};
    const Motion m = analyse_motion(w, k0, k1, range_rate(w, k0, k1, t1), th, t1);
    std::vector<bool> bad(k1 - k0, false);  // the two windows around a refused boundary
    bool any = false;
    for (std::size_t k = 0; k < m.boundaries(); ++k)
        if (m.refused(k)) bad[k] = bad[k + 1] = any = true;
    if (!any) return {k0, k1};
    std::vector<std::pair<std::size_t, std::size_t>> runs;
    for (std::size_t k = 0; k < bad.size();) {
        if (bad[k]) {
            ++k;
            continue;
        }
        const std::size_t s = k;
        while (k < bad.size() && !bad[k]) ++k;
        runs.emplace_back(k0 + s, k0 + k);
    }
    std::stable_sort(runs.begin(), runs.end(),
                     [](auto& a, auto& b) { return a.second - a.first > b.second - b.first; });
    std::pair<std::size_t, std::size_t> best{0, 0};
    for (const auto& [a, b] : runs) {
        if (b - a <= best.second - best.first) break;  // sorted: nothing longer follows
        const auto r = static_run(w, a, b, min_windows, th, t1, depth + 1);
        if (r.second - r.first > best.second - best.first) best = r;
    }
    return best;
}

}  // namespace

std::optional<StaticStretch> LogChecker::longest_static_stretch(double min_s) const {
    const double t1 = config_.timing.sample_period_s;
    const std::size_t full = complete_windows(windows_, per_window_);
    const auto min_windows = static_cast<std::size_t>(
        std::max(3.0, std::ceil(min_s / (static_cast<double>(per_window_) * t1))));
    const auto [a, b] = static_run(windows_, 0, full, min_windows, th_, t1, 0);
    if (b <= a) return std::nullopt;
    StaticStretch s;
    s.first_tick = static_cast<long>(a) * per_window_ + 1;
    s.last_tick = static_cast<long>(b) * per_window_;
    s.first_log_time_s = windows_[a].start_log_time_s;
    s.last_log_time_s = windows_[b - 1].end_log_time_s;
    return s;
}

std::optional<LogGlitch> LogChecker::worst_glitch() const {
    if (!glitches_on_ || windows_.empty()) return std::nullopt;
    std::optional<LogGlitch> worst;
    double worst_ratio = 0.0;
    std::vector<double> steps(windows_.size());
    const double pulse[2] = {config_.pulses.gyro_rad, config_.pulses.accel_mps};
    for (std::size_t c = 0; c < 6; ++c) {
        for (std::size_t k = 0; k < windows_.size(); ++k)
            steps[k] = windows_[k].mean_abs_step[static_cast<int>(c)];
        const double typical = median(steps);
        // a floor of 20 pulses: a channel still to within its quantization is not judged by it
        const double floor = std::max(th_.glitch_factor * typical, 20.0 * pulse[c / 3]);
        const double dev = isolated_dev_[c];
        if (!(floor > 0.0) || !(dev > floor)) continue;
        const double ratio = dev / floor;
        if (ratio <= worst_ratio) continue;
        worst_ratio = ratio;
        worst = isolated_[c];
        worst->typical = typical;
    }
    if (!worst) return worst;
    LogGlitch& g = *worst;
    const bool gyro = g.channel < 3;
    const double unit = gyro ? rad_to_deg(1.0) * 3600.0 : 1.0;
    const char* u = gyro ? " arcsec" : " m/s";
    const char* axes[3] = {"x1", "y1", "z1"};
    g.message =
        "a glitch at log time " + num("%.3f", g.log_time_s) + " s (tick " + std::to_string(g.tick) +
        " of the record): " + (gyro ? "gyro " : "accelerometer ") + axes[g.channel % 3] +
        " reads " + num("%.4g", g.value * unit) + u + " in one tick, its neighbours " +
        num("%.4g", g.before * unit) + " and " + num("%.4g", g.after * unit) + u + ", " +
        num("%.0f",
            isolated_dev_[static_cast<std::size_t>(g.channel)] / std::max(g.typical, 1e-300)) +
        " x the channel's typical change from tick to tick (" + num("%.3g", g.typical * unit) + u +
        "): a single corrupt row, not motion; the longest static stretch cannot be told "
        "from one the glitch broke";
    return worst;
}

}  // namespace sinsalign
