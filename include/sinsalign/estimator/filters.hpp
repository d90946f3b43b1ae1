// The Chebyshev filters of the seed, eqs (6)-(7), (9)-(10), (40)-(41), and the running mean
// (42)-(43). See docs/filters.md for the design procedure, the chosen parameters and why.
//
// Two halves:
//  * design (may allocate, validates and throws std::invalid_argument): design_chebyshev()
//    turns ChebyshevParams into poles, the seed's direct-form coefficients d, b and the data the
//    runtime filter is built from; frequency_response() and tabulate_response() evaluate it.
//  * runtime (per tick: no allocation, no exception, fixed work, same inputs -> same bits):
//    IirFilter<Channels>, a cascade of at most two second-order sections, and
//    RunningMean<Channels>.
//
// The seed's direct form (6) with double coefficients is NOT used at run time: for the 4-pole
// designs its denominator at z = 1 is 5.9e-10 (t1) or 3.7e-11 (χ), the difference of numbers ~6,
// so rounding b_i to double moves the DC gain by 6.9e-7 (t1) and 1.5e-5 (χ) (docs/filters.md).
// d and b are kept for the tables and the CSV only.
#pragma once

#include <Eigen/Core>
#include <array>
#include <complex>
#include <string>
#include <vector>

#include "sinsalign/estimator/config.hpp"

namespace sinsalign {

/// A designed Chebyshev type I low-pass filter in the seed's form (7)/(10)/(41):
///   H(z) = Σ_{j=0}^{nz} d_j z^-j / (1 − Σ_{i=1}^{np} b_i z^-i)
///        = K (1 + z^-1)^nz / Π_i (1 − p_i z^-1),   K = Π_i (1 − p_i) / 2^nz,  so H(1) = 1.
struct DigitalFilterDesign {
    std::vector<double> d;  ///< numerator d_0..d_nz (the seed's d_1j / d_j)
    /// b_1..b_np (the seed's b_1i / b_i); NOTE the sign: the denominator is 1 − Σ b_i z^-i
    std::vector<double> b;
    /// Digital poles p_i, in conjugate pairs (upper half first), one pair per second-order section
    /// in cascade order: the pair farthest from the unit circle first.
    std::vector<std::complex<double>> poles;
    /// 1 − p_i, same order, computed from the analog pole without cancellation (p_i is within
    /// 1e-3 of 1 for the defaults, where 1 − p_i in double would lose five digits).
    std::vector<std::complex<double>> one_minus_poles;
    /// Prewarped analog poles s_i (rad/s), same order: p_i = (1 + s_i T/2) / (1 − s_i T/2).
    std::vector<std::complex<double>> analog_poles;
    int zeros = 0;      ///< nz, all at z = −1
    double gain = 1.0;  ///< K
    double sample_period_s = 0.0;
    ChebyshevParams params;
};

/// Designs the Chebyshev type I low-pass of p (order 2 or 4, ripple_db > 0,
/// 0 < edge_hz < 0.5 / sample_period_s) with `zeros` (0, 1 or 2, at most the order) zeros at
/// z = −1 and unit DC gain. Analog prototype poles with the edge prewarped to
/// ω_a = (2/T) tan(π f_edge T), then the bilinear transform z = (1 + sT/2)/(1 − sT/2): the poles
/// equal scipy.signal.cheby1(n, r, f_edge, fs=1/T, output='zpk')'s.
/// Throws std::invalid_argument naming the offending value.
DigitalFilterDesign design_chebyshev(const ChebyshevParams& p, int zeros, double sample_period_s);

/// The seed's three filters designed from FilterDesign, each with the seed's two zeros.
struct SeedFilters {
    DigitalFilterDesign t1;   ///< (6)-(7) at T1
    DigitalFilterDesign t;    ///< (9)-(10) at T
    DigitalFilterDesign chi;  ///< (40)-(41) at T
};
SeedFilters design_seed_filters(const FilterDesign& f, double sample_period_s,
                                double step_period_s);

/// Number of zeros at z = −1 of the seed's structures: "two zeros" in (7), (10) and (41).
inline constexpr int kSeedFilterZeros = 2;

/// H(e^{j2πfT}) evaluated from the factored form (accurate near DC, where the direct form is not).
std::complex<double> frequency_response(const DigitalFilterDesign& d, double f_hz);

/// Group delay at DC in samples: Σ_i Re(p_i/(1 − p_i)) + nz/2. A ramp x[n] = x0 + c n comes out,
/// once settled, as x[n] − τ c.
double dc_group_delay_samples(const DigitalFilterDesign& d);

/// (43): (1/n) Σ_{k=0}^{n−1} z^-k at z = e^{j2πfT}. Throws std::invalid_argument unless n >= 1
/// and sample_period_s > 0.
std::complex<double> running_mean_response(int n, double f_hz, double sample_period_s);

/// One point of a tabulated frequency response.
struct ResponsePoint {
    double f_hz = 0.0;
    double gain = 0.0;       ///< |H|
    double gain_db = 0.0;    ///< 20 log10 |H|, floored at −400 dB
    double phase_deg = 0.0;  ///< arg H in (−180, 180]
};

/// |H| and arg H on `points` (>= 2) log-spaced frequencies from f_min_hz to f_max_hz inclusive
/// (0 < f_min_hz < f_max_hz). Throws std::invalid_argument otherwise.
std::vector<ResponsePoint> tabulate_response(const DigitalFilterDesign& d, double f_min_hz,
                                             double f_max_hz, int points);
/// The same for the running mean (43) of n samples at sample_period_s.
std::vector<ResponsePoint> tabulate_running_mean(int n, double sample_period_s, double f_min_hz,
                                                 double f_max_hz, int points);
/// CSV text with the header `f_hz,gain,gain_db,phase_deg` (what tools/plot_filters.py reads).
std::string response_csv(const std::vector<ResponsePoint>& table);

namespace detail {

/// One second-order section in "delta" form (docs/filters.md, "Runtime structure"):
///   y[n] = y[n−1] + Δy[n],
///   Δy[n] = Δy[n−1] + (g·N(x) − c·y[n−1] − e·Δy[n−1]),
/// with N(x) = x[n], x[n] + x[n−1] or x[n] + 2x[n−1] + x[n−2] for 0, 1, 2 zeros at z = −1,
/// c = |1 − p|² = A(1), e = 1 − |p|², g = c / 2^zeros. This is the direct form I recursion
/// y = −a1 y[n−1] − a2 y[n−2] + g N(x) with a1 = c − 2 + e, a2 = 1 − e rewritten around z = 1:
/// its coefficients are small numbers known to full relative precision instead of −2 and 1.
struct SectionCoeffs {
    double c = 0.0;
    double e = 0.0;
    double g = 0.0;
    int zeros = 0;
    double delay_samples = 0.0;  ///< DC group delay of this section
};

/// The sections of a design (one per conjugate pair, in the design's order); at most 2.
struct Sections {
    std::array<SectionCoeffs, 2> s{};
    int count = 0;
};
Sections make_sections(const DigitalFilterDesign& d);

}  // namespace detail

/// The runtime filter: a cascade of the design's second-order sections on `Channels` independent
/// channels at once. A default-constructed filter has no sections and passes its input through.
/// Per step: no allocation, no exception, fixed work, plain double arithmetic.
template <int Channels>
class IirFilter {
  public:
    using Vec = Eigen::Array<double, Channels, 1>;

    IirFilter() { reset(Vec::Zero()); }
    explicit IirFilter(const DigitalFilterDesign& d) : sec_(detail::make_sections(d)) {
        reset(Vec::Zero());
        // the seed's 4-pole designs: the zeros go with the second section (make_sections)
        seed_structure_ = sec_.count == 2 && sec_.s[0].zeros == 0 && sec_.s[1].zeros == 2;
        for (int i = 0; i < sec_.count; ++i) {
            const detail::SectionCoeffs& k = sec_.s[static_cast<std::size_t>(i)];
            packed_[static_cast<std::size_t>(i)] = {Vec::Constant(k.g), Vec::Constant(k.c),
                                                    Vec::Constant(k.e)};
        }
    }

    /// State = the steady state for the constant input x (every past input equal to x): the
    /// output is x, and stays exactly x (bit for bit) while the input stays x.
    void reset(const Vec& x) noexcept { reset_ramp(x, Vec::Zero()); }

    /// State = the steady state for the ramp x[k] = x + k·increment, k <= 0, where k = 0 is the
    /// sample just consumed: output() = x − τ·increment (τ = dc_group_delay_samples). Starts the
    /// T1 filters on cumulative angles and velocities without ringing.
    void reset_ramp(const Vec& x, const Vec& increment) noexcept {
        Vec in = x;
        for (int i = 0; i < sec_.count; ++i) {
            State& st = state_[static_cast<std::size_t>(i)];
            const Vec out = in - sec_.s[static_cast<std::size_t>(i)].delay_samples * increment;
            st.x1 = in;
            st.x2 = in - increment;
            st.y1 = out;
            st.dy1 = increment;
            in = out;
        }
        y_ = in;
    }

    /// One sample in, one sample out.
    const Vec& step(const Vec& x) noexcept {
        if (seed_structure_) return step_seed(x);
        Vec in = x;
        for (int i = 0; i < sec_.count; ++i) {
            const detail::SectionCoeffs& k = sec_.s[static_cast<std::size_t>(i)];
            State& st = state_[static_cast<std::size_t>(i)];
            Vec n;
            if (k.zeros == 2) {
                n = (in + st.x2) + 2.0 * st.x1;  // exactly 4x for a constant input
            } else if (k.zeros == 1) {
                n = in + st.x1;
            } else {
                n = in;
            }
            const Vec r = (k.g * n - k.c * st.y1) - k.e * st.dy1;
            const Vec dy = st.dy1 + r;
            const Vec y = st.y1 + dy;
            st.x2 = st.x1;
            st.x1 = in;
            st.dy1 = dy;
            st.y1 = y;
            in = y;
        }
        y_ = in;
        return y_;
    }

    const Vec& output() const noexcept { return y_; }
    int sections() const noexcept { return sec_.count; }

  private:
    /// step() for the seed's structure, a section without zeros, then one with two: the same
    /// operations in the same order, without the loop and the branches, the coefficients held per
    /// channel. (The first section's x1, x2 are never read: left alone.)
    const Vec& step_seed(const Vec& x) noexcept {
        State& a = state_[0];
        const Packed& ka = packed_[0];
        const Vec r = (ka.g * x - ka.c * a.y1) - ka.e * a.dy1;
        a.dy1 += r;
        a.y1 += a.dy1;
        State& b = state_[1];
        const Packed& kb = packed_[1];
        const Vec n = (a.y1 + b.x2) + 2.0 * b.x1;  // exactly 4x for a constant input
        const Vec rb = (kb.g * n - kb.c * b.y1) - kb.e * b.dy1;
        b.x2 = b.x1;
        b.x1 = a.y1;
        b.dy1 += rb;
        b.y1 += b.dy1;
        y_ = b.y1;
        return y_;
    }
    struct Packed {
        Vec g, c, e;
    };
    struct State {
        Vec x1, x2;  ///< x[n−1], x[n−2] (section input)
        Vec y1;      ///< y[n−1]
        Vec dy1;     ///< y[n−1] − y[n−2]
    };
    detail::Sections sec_{};
    std::array<State, 2> state_{};
    std::array<Packed, 2> packed_{};
    bool seed_structure_ = false;
    Vec y_;
};

/// (42): the running mean m[k] = m[k−1]·(k−1)/k + x[k]/k over the k samples added since reset()
/// (the seed's k = n − n_H; the caller starts adding at n_H + 1). Evaluated as
/// m += (x − m)/k, the same recursion, which keeps a constant input exactly constant.
template <int Channels>
class RunningMean {
  public:
    using Vec = Eigen::Array<double, Channels, 1>;

    RunningMean() { reset(); }
    void reset() noexcept {
        m_.setZero();
        k_ = 0;
    }
    void add(const Vec& x) noexcept {
        ++k_;
        m_ += (x - m_) / static_cast<double>(k_);
    }
    /// Zero before the first add, as in (42).
    const Vec& mean() const noexcept { return m_; }
    long count() const noexcept { return k_; }

  private:
    Vec m_;
    long k_ = 0;
};

}  // namespace sinsalign
