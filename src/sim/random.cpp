#include "sinsalign/sim/random.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace sinsalign {

double Rng::uniform(double a, double b) noexcept {
    const double v = a + (b - a) * uniform();
    return v < b ? v : a;  // (b − a)·u may round up to b − a
}

double Rng::normal() noexcept {
    if (has_spare_) {
        has_spare_ = false;
        return spare_;
    }
    double u, v, s;
    do {
        u = 2.0 * uniform() - 1.0;  // exact: uniform() is a multiple of 2^-53
        v = 2.0 * uniform() - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
}

double gauss_markov_integral_factor(double x) {
    if (x < 0.05) {
        // g(x) = Σ_{k>=3} (−1)^{k+1} (2^{k−1} − 2) x^k / k!
        // through k = 12: the first term left out is below 3e-19 of the sum for x < 0.05
        constexpr double c[10] = {1.0 / 3.0,          -1.0 / 4.0,       7.0 / 60.0,
                                  -1.0 / 24.0,        31.0 / 2520.0,    -1.0 / 320.0,
                                  127.0 / 181440.0,   -17.0 / 120960.0, 511.0 / 19958400.0,
                                  -341.0 / 79833600.0};
        double sum = 0.0;
        for (int k = 9; k >= 0; --k) sum = c[k] + x * sum;
        return x * x * x * sum;
    }
    return x + 2.0 * std::expm1(-x) - 0.5 * std::expm1(-2.0 * x);
}

namespace {
void check_nonnegative(const char* name, double v) {
    if (!(std::isfinite(v) && v >= 0.0))
        throw std::invalid_argument(std::string("RandomSensorErrors: ") + name + " = " +
                                    std::to_string(v) + " must be finite and >= 0");
}
}  // namespace

RandomSensorErrors::RandomSensorErrors(const RandomErrors& r, double t1_s, Rng rng)
    : rng_(std::move(rng)) {
    if (!(std::isfinite(t1_s) && t1_s > 0.0))
        throw std::invalid_argument("RandomSensorErrors: t1_s = " + std::to_string(t1_s) +
                                    " must be finite and > 0");
    check_nonnegative("gyro ARW", r.gyro_arw_radprs);
    check_nonnegative("accel VRW", r.accel_vrw_mpsprs);
    check_nonnegative("gyro bias instability", r.gyro_bias_instability_radps);
    check_nonnegative("accel bias instability", r.accel_bias_instability_mps2);
    check_nonnegative("gyro bias correlation time", r.gyro_bias_correlation_s);
    check_nonnegative("accel bias correlation time", r.accel_bias_correlation_s);
    for (int i = 0; i < 6; ++i) {
        const bool gyro = i < 3;
        const double n = gyro ? r.gyro_arw_radprs : r.accel_vrw_mpsprs;
        const double sigma = gyro ? r.gyro_bias_instability_radps : r.accel_bias_instability_mps2;
        const double tau = gyro ? r.gyro_bias_correlation_s : r.accel_bias_correlation_s;
        Channel& c = ch_[static_cast<std::size_t>(i)];
        if (n > 0.0) {
            c.white = true;
            c.white_step = n * std::sqrt(t1_s);
        }
        if (sigma > 0.0) {
            if (!(tau > 0.0))
                throw std::invalid_argument(
                    "RandomSensorErrors: a Gauss-Markov bias needs a correlation time > 0");
            const double x = t1_s / tau;
            const double one_minus_phi = -std::expm1(-x);
            const double one_minus_phi2 = -std::expm1(-2.0 * x);
            c.markov = true;
            c.phi = std::exp(-x);
            c.b_gain = sigma * std::sqrt(one_minus_phi2);
            c.i_from_b = tau * one_minus_phi;
            // Cov(w1, w2) / sqrt(Var w1) = σ τ (1 − φ)² / sqrt(1 − φ²)
            c.i_from_n1 = sigma * tau * one_minus_phi * one_minus_phi / std::sqrt(one_minus_phi2);
            // Var w2 − Cov²/Var w1 = σ²τ² [2 g(x) − (1 − φ)³ / (1 + φ)]
            const double rest =
                2.0 * gauss_markov_integral_factor(x) -
                one_minus_phi * one_minus_phi * one_minus_phi / (2.0 - one_minus_phi);
            c.i_from_n2 = sigma * tau * std::sqrt(rest > 0.0 ? rest : 0.0);
        }
        active_ = active_ || c.white || c.markov;
    }
    // The Gauss-Markov initial states from the stationary distribution N(0, σ²).
    for (int i = 0; i < 6; ++i) {
        Channel& c = ch_[static_cast<std::size_t>(i)];
        if (c.markov) {
            const double sigma =
                i < 3 ? r.gyro_bias_instability_radps : r.accel_bias_instability_mps2;
            c.b = sigma * rng_.normal();
        }
    }
}

void RandomSensorErrors::add(Eigen::Array<double, 6, 1>& x) noexcept {
    for (int i = 0; i < 6; ++i) {
        Channel& c = ch_[static_cast<std::size_t>(i)];
        if (c.white) c.walk += c.white_step * rng_.normal();
        if (c.markov) {
            const double n1 = rng_.normal();
            const double n2 = rng_.normal();
            c.integral += c.i_from_b * c.b + c.i_from_n1 * n1 + c.i_from_n2 * n2;
            c.b = c.phi * c.b + c.b_gain * n1;
        }
        x[i] += c.walk + c.integral;
    }
}

Eigen::Array<double, 6, 1> RandomSensorErrors::bias() const noexcept {
    Eigen::Array<double, 6, 1> b;
    for (int i = 0; i < 6; ++i) b[i] = ch_[static_cast<std::size_t>(i)].b;
    return b;
}

}  // namespace sinsalign
