// Noise identification of a static record (issue 24): the overlapping Allan variance of each
// sensor channel, streamed with bounded memory, and the fit of its noise terms. Estimator side:
// it sees only the readings and the sampling period. docs/noise.md derives the rules and gives
// the figures they were chosen on.
//
// Model of the Allan variance of a rate channel (IEEE Std 952-1997 terms and a first-order
// Gauss-Markov bias of steady-state σ and correlation time τc):
//   AVAR(T) = 3Q²/T² + N²/T + σ² τc²/T² (2T/τc − 3 + 4e^{−T/τc} − e^{−2T/τc}) + K² T/3
// Q: angle (velocity) white noise, quantization included; N: white rate noise (angle random walk
// ARW, velocity random walk VRW); (σ, τc): the Gauss-Markov bias (the meaning of the scenario's
// bias_instability_* and bias_correlation_s); K: rate (acceleration) random walk.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sinsalign {

/// One Allan curve: cluster times T = m T1, the overlapping Allan variance, its equivalent
/// degrees of freedom and the number of second differences averaged.
struct AllanCurve {
    double period_s = 0.0;   ///< T1
    std::int64_t ticks = 0;  ///< samples of the record
    std::vector<double> tau_s, avar, edf;
    std::vector<std::int64_t> terms;
};

/// Streams one channel's per-tick increments (rad or m/s) into the overlapping Allan variance at
/// about 10 cluster sizes per decade. Level 0 uses every tick for m = 1 ... 63; level j ≥ 1 keeps
/// every 2^j-th cumulative reading and serves m = 2^j · {40, 50, 63} with an overlap step of 2^j
/// (≤ m/20, where the estimator's efficiency equals the full overlap's). Memory: fixed
/// (kLevels rings of 127 readings); per tick: no allocation, no exception, ≈ 20 + 6 operations.
/// The cumulative reading is kept less the first increment per tick (compensated sum), so that
/// the second differences of a large constant rate (gravity, the Earth rate) do not cancel.
class AllanAccumulator {
  public:
    static constexpr int kLevels = 40;
    static constexpr int kRing = 127;  ///< 2 · 63 + 1

    explicit AllanAccumulator(double period_s);
    void add(double increment) noexcept;
    /// The curve of the record so far: every cluster size with at least one second difference.
    AllanCurve curve() const;
    std::int64_t ticks() const noexcept { return ticks_; }

  private:
    struct Level {
        std::array<double, 2 * kRing> ring{};  ///< each reading at newest and newest + kRing
        std::int64_t samples = 0;
        int newest = 0;  ///< the ring's index of the last sample, (samples − 1) % kRing
        std::array<double, 16> sum{};
    };
    void push(int level, double value) noexcept;

    double period_s_;
    std::int64_t ticks_ = 0;
    bool have_reference_ = false;
    double reference_ = 0.0;  ///< the first increment: the removed ramp per tick
    double sum_ = 0.0, comp_ = 0.0;
    std::array<Level, kLevels> levels_{};
};

/// The rules of the fit (docs/noise.md); the defaults are the ones the figures were taken with.
struct NoiseFitOptions {
    /// The channel's pulse weight (rad or m/s); 0: unknown or none. The fit starts at the first T
    /// where the rounding's AVAR q²/(4T²) is at most `quantization_share` of the measured AVAR.
    double quantum = 0.0;
    double quantization_share = 0.5;
    double range_end_fraction = 1.0 / 3.0;  ///< the fit ends at T = L/3
    double chi2_max = 3.0;         ///< above it the start moves up (unmodelled short-T motion)
    double min_decades = 1.5;      ///< ... while this much range remains
    double min_share = 0.5;        ///< a GM or K term must carry this share of the model somewhere
    int reweightings = 3;          ///< weights from the model after the first fit
    double sigma_inflation = 3.0;  ///< formal σ × this (neighbouring T points are correlated)
};

/// The fitted terms of one channel, SI: Q rad or m/s, N rad/√s or (m/s)/√s, σ rad/s or m/s²,
/// K rad/s/√s or m/s²/√s. A term not in the chosen model is 0; each value has its σ.
struct NoiseFit {
    std::string model;  ///< "Q+N", "Q+N+K", "Q+N+GM" or "Q+N+GM+K"
    double quantization = 0.0, quantization_sigma = 0.0;
    double white = 0.0, white_sigma = 0.0;
    double gm_sigma = 0.0, gm_sigma_sigma = 0.0, gm_correlation_s = 0.0;
    double random_walk = 0.0, random_walk_sigma = 0.0;
    double from_s = 0.0, to_s = 0.0;  ///< the fitted range of T
    int points = 0;
    double chi2_per_dof = 0.0;
    bool fits_model = false;  ///< χ²/dof ≤ chi2_max
    bool fitted = false;      ///< false: fewer than 6 points in range (record too short)
    double allan_min = 0.0, allan_min_tau_s = 0.0;  ///< the smallest Allan deviation up to L/3
};

/// Fits the model to a curve (docs/noise.md, "The rules").
NoiseFit fit_noise(const AllanCurve& curve, const NoiseFitOptions& options);

/// The fitted model's AVAR at T (the sum of the terms of the header comment).
double noise_model_avar(const NoiseFit& f, double tau_s) noexcept;

/// AVAR of a unit-variance first-order Gauss-Markov process at T for correlation time τc.
double gauss_markov_avar(double tau_s, double correlation_s) noexcept;

/// The pulse weight of a channel's increments when they lie on a lattice k·q (counts times a
/// weight; |k − round k| ≤ 1e-6 for every one), else 0. For a prefix of the record.
double detect_quantum(const std::vector<double>& increments);

}  // namespace sinsalign
