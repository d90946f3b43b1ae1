// The overlapping Allan variance, streamed, and the fit of its noise terms (allan.hpp;
// docs/noise.md gives the rules and the figures they were chosen on).
#include "sinsalign/estimator/allan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sinsalign/core/numerics.hpp"

namespace sinsalign {

namespace {

// Cluster sizes per level: level 0 every tick, level j ≥ 1 m = 2^j r with step 2^j.
constexpr std::array<int, 16> kLevel0 = {1, 2, 3, 4, 5, 6, 8, 10, 13, 16, 20, 25, 32, 40, 50, 63};
constexpr std::array<int, 3> kUpper = {40, 50, 63};

int cluster_count(int level) { return level == 0 ? 16 : 3; }
int cluster_ratio(int level, int i) { return level == 0 ? kLevel0[i] : kUpper[i]; }

// Equivalent degrees of freedom of the overlapping AVAR of n rate samples at cluster size m
// (Howe, Allan & Barnes 1981): white rate noise and random-walk rate noise; the smaller.
double edf(double n, double m) {
    const double white =
        (3.0 * (n - 1.0) / (2.0 * m) - 2.0 * (n - 2.0) / n) * 4.0 * m * m / (4.0 * m * m + 5.0);
    const double rw = (n - 2.0) / m * ((n - 1.0) * (n - 1.0) - 3.0 * m * (n - 1.0) + 4.0 * m * m) /
                      ((n - 3.0) * (n - 3.0));
    return std::max(1.0, std::min(white, rw));
}

}  // namespace

AllanAccumulator::AllanAccumulator(double period_s) : period_s_(period_s) {
    for (int j = 0; j < kLevels; ++j) push(j, 0.0);  // θ(0) = 0 is every level's first sample
}

namespace {

// sum[c] += (θ − 2θ_{−r_c} + θ_{−2r_c})² for every cluster c of a level, all of them past their
// first 2r_c readings: the offsets known at compile time, two clusters per SSE2 step (the same
// operations lane by lane, so the same bits as one cluster at a time).
template <const auto& kRatio>
inline void add_second_differences(const double* back, double value, double* sum) noexcept {
    constexpr std::size_t n = kRatio.size();
    std::size_t c = 0;
#if defined(__SSE2__)
    const __m128d v = _mm_set1_pd(value), two = _mm_set1_pd(2.0);
    for (; c + 1 < n; c += 2) {
        const __m128d b1 = _mm_loadh_pd(_mm_load_sd(back - kRatio[c]), back - kRatio[c + 1]);
        const __m128d b2 =
            _mm_loadh_pd(_mm_load_sd(back - 2 * kRatio[c]), back - 2 * kRatio[c + 1]);
        const __m128d d = _mm_add_pd(_mm_sub_pd(v, _mm_mul_pd(two, b1)), b2);
        _mm_storeu_pd(sum + c, _mm_add_pd(_mm_loadu_pd(sum + c), _mm_mul_pd(d, d)));
    }
#endif
    for (; c < n; ++c) {
        const double d = value - 2.0 * back[-kRatio[c]] + back[-2 * kRatio[c]];
        sum[c] += d * d;
    }
}

}  // namespace

void AllanAccumulator::push(int level, double value) noexcept {
    Level& l = levels_[level];
    const std::int64_t i = l.samples++;
    if (i > 0 && ++l.newest == kRing) l.newest = 0;  // = i % kRing, kept without a division
    // every reading twice, kRing apart, so that the readings r and 2r back (r <= 63) are at
    // newest + kRing − r and − 2r without a wrap
    l.ring[l.newest] = l.ring[l.newest + kRing] = value;
    const double* back = l.ring.data() + l.newest + kRing;
    if (i >= 2 * 63) {  // every cluster has its second differences
        if (level == 0)
            add_second_differences<kLevel0>(back, value, l.sum.data());
        else
            add_second_differences<kUpper>(back, value, l.sum.data());
        return;
    }
    const int n = cluster_count(level);
    for (int c = 0; c < n; ++c) {
        const int r = cluster_ratio(level, c);
        if (i < 2 * r) break;
        const double d = value - 2.0 * back[-r] + back[-2 * r];
        l.sum[c] += d * d;
    }
}

void AllanAccumulator::add(double increment) noexcept {
    if (!have_reference_) {
        reference_ = increment;
        have_reference_ = true;
    }
    // Neumaier's compensated sum of the increments less the reference ramp (numerics.hpp).
    neumaier_add(sum_, comp_, increment - reference_);
    const double theta = sum_ + comp_;
    const std::int64_t k = ++ticks_;
    // level j takes every 2^j-th reading: levels 0 ... (trailing zeros of k)
    const int top = std::min(std::countr_zero(static_cast<std::uint64_t>(k)), kLevels - 1);
    for (int j = 0; j <= top; ++j) push(j, theta);
}

AllanCurve AllanAccumulator::curve() const {
    AllanCurve c;
    c.period_s = period_s_;
    c.ticks = ticks_;
    for (int j = 0; j < kLevels; ++j) {
        const Level& l = levels_[j];
        for (int i = 0; i < cluster_count(j); ++i) {
            const int r = cluster_ratio(j, i);
            const std::int64_t count = std::max<std::int64_t>(l.samples - 2 * r, 0);
            if (count == 0) continue;
            const double tau = std::ldexp(static_cast<double>(r), j) * period_s_;
            c.tau_s.push_back(tau);
            c.avar.push_back(l.sum[i] / (2.0 * tau * tau * static_cast<double>(count)));
            c.edf.push_back(edf(static_cast<double>(l.samples - 1), r));
            c.terms.push_back(count);
        }
    }
    return c;
}

double gauss_markov_avar(double tau_s, double correlation_s) noexcept {
    const double x = tau_s / correlation_s;
    if (x < 1e-3) return (2.0 / 3.0) * x - 0.5 * x * x + (7.0 / 30.0) * x * x * x;
    return (2.0 * x - 3.0 + 4.0 * std::exp(-x) - std::exp(-2.0 * x)) / (x * x);
}

double detect_quantum(const std::vector<double>& increments) {
    if (increments.size() < 8) return 0.0;
    std::vector<double> u(increments);
    std::sort(u.begin(), u.end());
    // values that differ by rounding only (a difference of counts times a weight) are one value
    const double scale = std::max(std::abs(u.front()), std::abs(u.back()));
    std::vector<double> levels{u.front()};
    for (double v : u)
        if (v - levels.back() > 1e-9 * scale) levels.push_back(v);
    if (levels.size() < 2 || levels.size() > increments.size() / 4) return 0.0;
    double q = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < levels.size(); ++i) q = std::min(q, levels[i] - levels[i - 1]);
    for (double v : levels) {
        const double k = v / q;
        if (std::abs(k - std::round(k)) > 1e-6 * std::max(1.0, std::abs(k))) return 0.0;
    }
    return q;
}

}  // namespace sinsalign
