#include "sinsalign/estimator/filters.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

namespace sinsalign {

namespace {

using cd = std::complex<double>;

std::string num(double v) {
    std::ostringstream os;
    os.precision(10);
    os << v;
    return os.str();
}

[[noreturn]] void fail(const std::string& what) {
    throw std::invalid_argument("design_chebyshev: " + what);
}

void validate(const ChebyshevParams& p, int zeros, double t) {
    if (!(std::isfinite(t) && t > 0.0))
        fail("sample_period_s = " + num(t) + " s must be finite and > 0");
    if (p.order != 2 && p.order != 4)
        fail("order = " + std::to_string(p.order) + " must be 2 or 4");
    if (!(std::isfinite(p.ripple_db) && p.ripple_db > 0.0))
        fail("ripple_db = " + num(p.ripple_db) + " dB must be finite and > 0");
    const double nyquist = 0.5 / t;
    if (!(std::isfinite(p.edge_hz) && p.edge_hz > 0.0 && p.edge_hz < nyquist))
        fail("edge_hz = " + num(p.edge_hz) + " Hz must be in (0, " + num(nyquist) +
             ") Hz, below the Nyquist frequency 0.5/T");
    if (zeros < 0 || zeros > 2 || zeros > p.order)
        fail("zeros = " + std::to_string(zeros) + " must be 0, 1 or 2 and at most the order " +
             std::to_string(p.order));
}

// Binomial coefficients of (1 + z^-1)^m, m <= 2.
double binom(int m, int j) { return (m == 2 && j == 1) ? 2.0 : 1.0; }

}  // namespace

DigitalFilterDesign design_chebyshev(const ChebyshevParams& p, int zeros, double sample_period_s) {
    validate(p, zeros, sample_period_s);
    const double t = sample_period_s;
    const int n = p.order;
    const double eps = std::sqrt(std::pow(10.0, p.ripple_db / 10.0) - 1.0);
    const double v = std::asinh(1.0 / eps) / n;
    const double wa = 2.0 / t * std::tan(std::numbers::pi * p.edge_hz * t);  // prewarped edge

    DigitalFilterDesign d;
    d.params = p;
    d.zeros = zeros;
    d.sample_period_s = t;
    // Pairs k = n/2 .. 1: θ_k = (2k−1)π/(2n); the largest θ is the pair farthest from the unit
    // circle (lowest Q), which goes first in the cascade.
    double gain = 1.0;
    for (int k = n / 2; k >= 1; --k) {
        const double th = (2.0 * k - 1.0) * std::numbers::pi / (2.0 * n);
        const cd s = wa * cd(-std::sinh(v) * std::sin(th), std::cosh(v) * std::cos(th));
        const cd w = 0.5 * t * s;
        const cd z = (1.0 + w) / (1.0 - w);
        const cd q = -2.0 * w / (1.0 - w);  // 1 − z without cancellation
        for (const bool upper : {true, false}) {
            d.analog_poles.push_back(upper ? s : std::conj(s));
            d.poles.push_back(upper ? z : std::conj(z));
            d.one_minus_poles.push_back(upper ? q : std::conj(q));
        }
        gain *= std::norm(q);
    }
    gain /= static_cast<double>(1 << zeros);
    d.gain = gain;
    for (int j = 0; j <= zeros; ++j) d.d.push_back(gain * binom(zeros, j));

    // Denominator Π (1 − p_i z^-1) = Π_pairs (1 + a1 z^-1 + a2 z^-2), b_i = −a_i.
    std::vector<double> a{1.0};
    for (std::size_t i = 0; i < d.poles.size(); i += 2) {
        const double a1 = -2.0 * d.poles[i].real();
        const double a2 = std::norm(d.poles[i]);
        std::vector<double> next(a.size() + 2, 0.0);
        for (std::size_t j = 0; j < a.size(); ++j) {
            next[j] += a[j];
            next[j + 1] += a1 * a[j];
            next[j + 2] += a2 * a[j];
        }
        a = std::move(next);
    }
    for (std::size_t i = 1; i < a.size(); ++i) d.b.push_back(-a[i]);
    return d;
}

SeedFilters design_seed_filters(const FilterDesign& f, double sample_period_s,
                                double step_period_s) {
    return {design_chebyshev(f.t1, kSeedFilterZeros, sample_period_s),
            design_chebyshev(f.t, kSeedFilterZeros, step_period_s),
            design_chebyshev(f.chi, kSeedFilterZeros, step_period_s)};
}

std::complex<double> frequency_response(const DigitalFilterDesign& d, double f_hz) {
    const double x = 2.0 * std::numbers::pi * f_hz * d.sample_period_s;  // ωT
    const double sh = std::sin(0.5 * x);
    const cd zinv = std::polar(1.0, -x);
    const cd one_minus_zinv(2.0 * sh * sh, std::sin(x));  // 1 − z^-1, accurate near DC
    const cd one_plus_zinv = 2.0 - one_minus_zinv;
    cd h = d.gain;
    for (int j = 0; j < d.zeros; ++j) h *= one_plus_zinv;
    for (const cd& q : d.one_minus_poles) h /= one_minus_zinv + q * zinv;  // 1 − p z^-1
    return h;
}

double dc_group_delay_samples(const DigitalFilterDesign& d) {
    double tau = 0.5 * d.zeros;
    for (const cd& q : d.one_minus_poles) tau += ((1.0 - q) / q).real();
    return tau;
}

std::complex<double> running_mean_response(int n, double f_hz, double sample_period_s) {
    if (n < 1)
        throw std::invalid_argument("running_mean_response: n = " + std::to_string(n) +
                                    " must be >= 1");
    if (!(std::isfinite(sample_period_s) && sample_period_s > 0.0))
        throw std::invalid_argument("running_mean_response: sample_period_s = " +
                                    num(sample_period_s) + " s must be finite and > 0");
    // (1/n) Σ z^-k = e^{−j(n−1)x} sin(nx) / (n sin x), x = πfT; x reduced modulo π so that the
    // removable singularities at f = m/T are handled (and sin(nx) keeps its accuracy).
    const double x = std::numbers::pi * f_hz * sample_period_s;
    const double m = std::nearbyint(x / std::numbers::pi);
    const double xr = x - m * std::numbers::pi;
    const double sign = (std::fmod(std::fabs(m) * (n - 1), 2.0) == 0.0) ? 1.0 : -1.0;
    double dirichlet;
    if (std::fabs(xr) < 1e-9) {
        const double nn = static_cast<double>(n);
        dirichlet = 1.0 - (nn * nn - 1.0) * xr * xr / 6.0;
    } else {
        dirichlet = std::sin(n * xr) / (n * std::sin(xr));
    }
    return sign * dirichlet * std::polar(1.0, -(n - 1) * x);
}

namespace {

std::vector<ResponsePoint> tabulate(const auto& h, double f_min_hz, double f_max_hz, int points,
                                    const char* who) {
    if (!(std::isfinite(f_min_hz) && std::isfinite(f_max_hz) && f_min_hz > 0.0 &&
          f_max_hz > f_min_hz))
        throw std::invalid_argument(std::string(who) + ": need 0 < f_min_hz < f_max_hz, got " +
                                    num(f_min_hz) + ", " + num(f_max_hz));
    if (points < 2)
        throw std::invalid_argument(std::string(who) + ": points = " + std::to_string(points) +
                                    " must be >= 2");
    std::vector<ResponsePoint> out;
    out.reserve(static_cast<std::size_t>(points));
    const double l0 = std::log10(f_min_hz);
    const double l1 = std::log10(f_max_hz);
    for (int i = 0; i < points; ++i) {
        const double f = (i == 0)            ? f_min_hz
                         : (i == points - 1) ? f_max_hz
                                             : std::pow(10.0, l0 + (l1 - l0) * i / (points - 1));
        const cd v = h(f);
        ResponsePoint r;
        r.f_hz = f;
        r.gain = std::abs(v);
        r.gain_db = 20.0 * std::log10(std::max(r.gain, 1e-20));
        r.phase_deg = std::arg(v) * 180.0 / std::numbers::pi;
        if (r.phase_deg <= -180.0) r.phase_deg += 360.0;
        out.push_back(r);
    }
    return out;
}

}  // namespace

std::vector<ResponsePoint> tabulate_response(const DigitalFilterDesign& d, double f_min_hz,
                                             double f_max_hz, int points) {
    return tabulate([&](double f) { return frequency_response(d, f); }, f_min_hz, f_max_hz, points,
                    "tabulate_response");
}

std::vector<ResponsePoint> tabulate_running_mean(int n, double sample_period_s, double f_min_hz,
                                                 double f_max_hz, int points) {
    (void)running_mean_response(n, 0.0, sample_period_s);  // validates n and T
    return tabulate([&](double f) { return running_mean_response(n, f, sample_period_s); },
                    f_min_hz, f_max_hz, points, "tabulate_running_mean");
}

std::string response_csv(const std::vector<ResponsePoint>& table) {
    std::string out = "f_hz,gain,gain_db,phase_deg\n";
    char line[160];
    for (const ResponsePoint& r : table) {
        std::snprintf(line, sizeof line, "%.10g,%.12g,%.6f,%.6f\n", r.f_hz, r.gain, r.gain_db,
                      r.phase_deg);
        out += line;
    }
    return out;
}

namespace detail {

Sections make_sections(const DigitalFilterDesign& d) {
    Sections out;
    const std::size_t pairs = d.analog_poles.size() / 2;
    if (pairs > out.s.size() || d.analog_poles.size() % 2 != 0 || d.zeros < 0 || d.zeros > 2 ||
        !(d.sample_period_s > 0.0))
        throw std::invalid_argument(
            "IirFilter: the design must come from design_chebyshev (at most 4 poles in "
            "conjugate pairs, 0..2 zeros)");
    const double t = d.sample_period_s;
    for (std::size_t i = 0; i < pairs; ++i) {
        const cd w = 0.5 * t * d.analog_poles[2 * i];
        const double den = std::norm(1.0 - w);
        SectionCoeffs& k = out.s[i];
        // The zeros go with the last (highest-Q) section.
        k.zeros = (i + 1 == pairs) ? d.zeros : 0;
        k.c = 4.0 * std::norm(w) / den;                             // |1 − p|² = A(1)
        k.e = -4.0 * w.real() / den;                                // 1 − |p|²
        k.g = k.c / static_cast<double>(1 << k.zeros);              // exact power-of-two scaling
        k.delay_samples = -(1.0 / w).real() - 1.0 + 0.5 * k.zeros;  // 2 Re(p/(1−p)) + zeros/2
    }
    out.count = static_cast<int>(pairs);
    return out;
}

}  // namespace detail

}  // namespace sinsalign
