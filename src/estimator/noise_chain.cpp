#include "sinsalign/estimator/noise_chain.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sinsalign {

// ---------------------------------------------------------------------------------------------
// The chain model for random inputs

const char* noise_path_name(NoisePath p) noexcept {
    switch (p) {
        case NoisePath::level:
            return "level";
        case NoisePath::vertical:
            return "vertical";
        case NoisePath::azimuth:
            return "azimuth";
        case NoisePath::drift:
            return "drift";
        case NoisePath::level_azimuth:
            return "level_azimuth";
        case NoisePath::level_drift:
            return "level_drift";
    }
    return "?";
}

NoiseChainModel::NoiseChainModel(const AlignmentConfig& s)
    : filters_(design_seed_filters(s.filters, s.timing.sample_period_s, s.timing.step_period_s)),
      gains_(design_observer_gains(s.observer, s.site().g_mps2)),
      g_(s.site().g_mps2),
      ratio_(s.timing.ratio()),
      sample_period_s_(s.timing.sample_period_s),
      step_period_s_(s.timing.step_period_s) {
    const long avg_from = std::lround(std::ceil(s.timing.average_from_s / step_period_s_ - 1e-9));
    n_mean_ = static_cast<int>(std::max(1L, s.timing.ticks_t() - avg_from));
    // Beyond 20 times the higher filter edge |H|² is below 1e-20 (the T filter and the χ filter
    // fall as f^-2 and f^-4 in amplitude); the step resolves each lobe of the running mean (42)
    // with 64 intervals and each loop's resonance with hundreds.
    const double edge = std::max(s.filters.t.edge_hz, s.filters.chi.edge_hz);
    f_max_hz_ = std::min(0.5 / step_period_s_, 20.0 * edge);
    const double df = 1.0 / (64.0 * window_s());
    intervals_ = std::clamp(static_cast<long>(std::ceil(f_max_hz_ / df)), 2000L, 4000000L);
    if (intervals_ % 2 != 0) ++intervals_;
}

std::complex<double> NoiseChainModel::loop_response(NoisePath p, double f) const {
    using C = std::complex<double>;
    const C s(0.0, 2.0 * std::numbers::pi * f);
    const ObserverGains& k = gains_;
    // second-order loops (34), (35)-(36), (38): e.g. azimuth, with u = ε_east / Ω cos(φ+μ):
    // σ̇ = δ − u, δ̇ = ω = −(K_α̇ σ̇ + K_α σ)  =>  δ = (K_α̇ s + K_α) / (s² + K_α̇ s + K_α) u
    const auto second = [&s](double a1, double a0) {
        return (a1 * s + a0) / (s * s + a1 * s + a0);
    };
    // leveling (30)-(32): θ = −g(L_q̈ s² + L_q̇ s + L_q) / (s³ + g L_q̈ s² + g L_q̇ s + g L_q) Δa/g
    const C level = g_ * ((k.l_qdd * s + k.l_qd) * s + k.l_q) /
                    (((s + g_ * k.l_qdd) * s + g_ * k.l_qd) * s + g_ * k.l_q);
    switch (p) {
        case NoisePath::level:
            return level;
        case NoisePath::vertical:
            return second(k.k_vdot, k.k_v);
        case NoisePath::azimuth:
            return second(k.k_alpha_rate, k.k_alpha);
        case NoisePath::drift:
            return second(k.k_omega, k.k_theta);
        case NoisePath::level_azimuth:
            return level * second(k.k_alpha_rate, k.k_alpha);
        case NoisePath::level_drift:
            return level * second(k.k_omega, k.k_theta);
    }
    return 1.0;
}

double NoiseChainModel::gain_sq(NoisePath p, double f) const {
    const double common = std::norm(frequency_response(filters_.t1, f)) *
                          std::norm(running_mean_response(ratio_, f, sample_period_s_)) *  // (8)
                          std::norm(frequency_response(filters_.t, f)) *
                          std::norm(frequency_response(filters_.chi, f)) *
                          std::norm(running_mean_response(n_mean_, f, step_period_s_));
    return common * std::norm(loop_response(p, f));
}

template <class F>
double NoiseChainModel::integrate(F&& integrand) const {
    const double h = f_max_hz_ / static_cast<double>(intervals_);
    double sum = integrand(0.0) + integrand(f_max_hz_);
    for (long i = 1; i < intervals_; ++i)
        sum += (i % 2 == 1 ? 4.0 : 2.0) * integrand(h * static_cast<double>(i));
    return sum * h / 3.0;
}

double NoiseChainModel::noise_equivalent_time_s(NoisePath p) const {
    const double one_sided = integrate([&](double f) { return gain_sq(p, f); });
    return 1.0 / (2.0 * one_sided);
}

double NoiseChainModel::gauss_markov_fraction(NoisePath p, double tau) const {
    if (!(tau > 0.0)) return 0.0;
    const double w = 2.0 * std::numbers::pi * tau;
    // ∫ S|H|² = σ² + 2∫_0^∞ S (|H|² − 1): the sharp peak of S at f = 0 (width 1/(2πτ)) meets
    // |H|² − 1 = O(f²) there, so the integrand stays smooth for any τ; beyond f_max |H|² = 0.
    const double inner = integrate([&](double f) {
        const double s = 2.0 * tau / (1.0 + (w * f) * (w * f));
        return s * (gain_sq(p, f) - 1.0);
    });
    const double tail =
        (2.0 / std::numbers::pi) * (0.5 * std::numbers::pi - std::atan(w * f_max_hz_));
    return std::max(0.0, 1.0 + 2.0 * inner - tail);
}

double NoiseChainModel::loop_only_time_s(NoisePath p) const noexcept {
    const double tw = window_s();
    const ObserverGains& k = gains_;
    double u2 = 0.0;  // ∫_0^∞ (1 − h_step)² dt = ‖(1 − L(s))/s‖²_2
    switch (p) {
        case NoisePath::level: {
            // (1 − L)/s = s² / (s³ + a2 s² + a1 s + a0): ‖·‖² = a1 / (2 (a1 a2 − a0))
            const double a2 = g_ * k.l_qdd, a1 = g_ * k.l_qd, a0 = g_ * k.l_q;
            u2 = a1 / (2.0 * (a1 * a2 - a0));
            break;
        }
        case NoisePath::vertical:  // (1 − L)/s = s/(s² + a1 s + a0): ‖·‖² = 1/(2 a1)
            u2 = 1.0 / (2.0 * k.k_vdot);
            break;
        case NoisePath::azimuth:
            u2 = 1.0 / (2.0 * k.k_alpha_rate);
            break;
        case NoisePath::drift:
            u2 = 1.0 / (2.0 * k.k_omega);
            break;
        default:
            return 0.0;
    }
    // ∫ (1 − h_step) dt = 0: the loops are of type 2 (3 for leveling), their step responses
    // overshoot by exactly as much as they lag.
    return tw * tw / (tw + 2.0 * u2);
}

bool noise_path_of(int i, int j, NoisePath* path) noexcept {
    const bool gyro = j < 3;
    NoisePath p{};
    switch (i) {
        case 0:  // α_x, α_z: the tilts
        case 2:
            if (gyro) return false;
            p = NoisePath::level;
            break;
        case 1:  // α_y: the azimuth
            p = gyro ? NoisePath::azimuth : NoisePath::level_azimuth;
            break;
        case 3:  // ε_x3, ε_y3: the drifts
        case 4:
            p = gyro ? NoisePath::drift : NoisePath::level_drift;
            break;
        case 5:  // Δa_y0
            if (gyro) return false;
            p = NoisePath::vertical;
            break;
        default:
            return false;
    }
    if (path != nullptr) *path = p;
    return true;
}

Eigen::Matrix<double, 6, 6> observer_noise_covariance(const NoiseChainModel& model,
                                                      const Eigen::Matrix<double, 6, 6>& jacobian,
                                                      const ReadingNoise& noise) {
    std::array<double, kNoisePathCount> t_eff{};
    for (int k = 0; k < kNoisePathCount; ++k)
        t_eff[static_cast<std::size_t>(k)] =
            model.noise_equivalent_time_s(static_cast<NoisePath>(k));
    Eigen::Matrix<double, 6, 6> c = Eigen::Matrix<double, 6, 6>::Zero();
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            NoisePath path{};
            if (!noise_path_of(i, j, &path)) continue;
            const ChannelNoise& n = noise[static_cast<std::size_t>(j)];
            const double frac =
                n.gm_sigma > 0.0 ? model.gauss_markov_fraction(path, n.gm_correlation_s) : 0.0;
            const double jac = jacobian(i, j);
            c(i, i) += jac * jac *
                       (n.white * n.white / t_eff[static_cast<std::size_t>(path)] +
                        n.gm_sigma * n.gm_sigma * frac);
        }
    }
    return c;
}

}  // namespace sinsalign
