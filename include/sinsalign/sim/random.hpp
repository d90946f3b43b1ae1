// Random numbers that repeat bit for bit and the random sensor errors (white noise and
// first-order Gauss-Markov biases) the simulator adds to the true readings. Simulation side.
// docs/montecarlo.md derives the discretization; the dispersions are in dispersion.hpp.
//
// Why our own sampler: std::normal_distribution (and std::uniform_real_distribution) are not
// specified algorithmically, so libstdc++ and libc++ give different numbers from the same engine.
// std::mt19937_64 is specified exactly (including its seeding from one integer), so everything
// here is built on its raw 64-bit outputs: uniforms from the top 53 bits, normals by Marsaglia's
// polar method (no trigonometric functions; std::sqrt is exact, std::log is the platform libm's).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>

#include "sinsalign/sim/truth.hpp"

namespace sinsalign {

/// SplitMix64's output function (Steele, Lea & Flood, 2014): a bijective 64-bit mixer whose
/// outputs for nearby inputs look unrelated. splitmix64(0) = 0xe220a8397b1dcdaf.
constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
    std::uint64_t z = x + 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/// The seed of the random stream of Monte Carlo run `index` of a campaign seeded with
/// `campaign_seed`: a function of the two numbers alone, so a run can be repeated on its own and
/// the thread count never changes a number.
constexpr std::uint64_t run_stream_seed(std::uint64_t campaign_seed, std::uint64_t index) noexcept {
    return splitmix64(splitmix64(campaign_seed) ^ splitmix64(index ^ 0xd1b54a32d192ed03ULL));
}

/// A deterministic random stream: std::mt19937_64 with our own uniform and normal samplers.
/// Per draw: no allocation, no exception.
class Rng {
  public:
    explicit Rng(std::uint64_t seed) : engine_(seed) {}

    /// The engine's next raw 64-bit output.
    std::uint64_t bits() noexcept { return engine_(); }
    /// Uniform on [0, 1): the top 53 bits of one output times 2^-53 (every value a multiple of
    /// 2^-53, exactly representable).
    double uniform() noexcept { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
    /// Uniform on [a, b) (a < b).
    double uniform(double a, double b) noexcept;
    /// Standard normal by Marsaglia's polar method; the second value of each accepted pair is
    /// kept for the next call.
    double normal() noexcept;

  private:
    std::mt19937_64 engine_;
    double spare_ = 0.0;
    bool has_spare_ = false;
};

/// Variance factor of the integral of a unit Gauss-Markov process over one step, for x = T/τ:
/// g(x) = x − 2(1 − e^−x) + (1 − e^−2x)/2 (= x³/3 − x⁴/4 + ... for small x, where the closed form
/// cancels; a series is used there). Var ∫_0^T b dt (given b(0)) = 2σ²τ² g(T/τ).
double gauss_markov_integral_factor(double x);

/// Random errors of the six sensors (gyro x, y, z, accelerometer x, y, z, instrument frame 1),
/// owned by SensorSimulator: per T1 tick it adds to the six true cumulative values
/// φ_1, W_1 (rad, m/s)
///  * white rate noise of PSD N² (N = ARW in rad/√s or VRW in (m/s)/√s): a random walk of the
///    cumulative value, W[k+1] = W[k] + N √T1 n;
///  * a first-order Gauss-Markov bias b (σ, τ), started from its stationary distribution
///    N(0, σ²), and its integral I, discretized exactly: with φ = e^{−T1/τ},
///      b[k+1] = φ b[k] + w1,   I[k+1] = I[k] + τ(1 − φ) b[k] + w2,
///    (w1, w2) zero-mean normal with Var w1 = σ²(1 − φ²), Cov = σ²τ(1 − φ)²,
///    Var w2 = 2σ²τ² g(T1/τ) (docs/montecarlo.md), drawn from two normals by Cholesky.
/// Draws come from the stream `rng`, which this object owns (a copy of the caller's stream at the
/// point of construction; copying the object copies the stream), in a fixed order:
/// per tick, per channel 0..5: the white normal (if N > 0), then the two Gauss-Markov normals (if
/// σ > 0). Channels whose parameters are zero draw nothing. Per tick: no allocation, no exception.
class RandomSensorErrors {
  public:
    /// Throws std::invalid_argument for a negative or non-finite parameter, a Gauss-Markov σ > 0
    /// with τ <= 0, or t1_s <= 0. Draws the Gauss-Markov initial states from `rng`.
    RandomSensorErrors(const RandomErrors& r, double t1_s, Rng rng);

    /// Adds this tick's random errors to the six true cumulative values.
    void add(Eigen::Array<double, 6, 1>& cumulative_true) noexcept;

    /// The current Gauss-Markov biases (rad/s, m/s²).
    Eigen::Array<double, 6, 1> bias() const noexcept;
    /// True when some channel draws numbers (any parameter > 0).
    bool active() const noexcept { return active_; }

  private:
    struct Channel {
        double white_step = 0.0;  ///< N √T1
        double phi = 1.0;         ///< e^{−T1/τ}
        double b_gain = 0.0;      ///< σ √(1 − φ²): w1 = b_gain n1
        double i_from_b = 0.0;    ///< τ (1 − φ)
        double i_from_n1 = 0.0;   ///< Cov / b_gain
        double i_from_n2 = 0.0;   ///< √(Var w2 − Cov²/Var w1)
        double walk = 0.0;        ///< W, the random walk of the white noise
        double integral = 0.0;    ///< I, the integral of the Gauss-Markov bias
        double b = 0.0;           ///< the Gauss-Markov bias
        bool white = false;
        bool markov = false;
    };
    Rng rng_;
    std::array<Channel, 6> ch_{};
    bool active_ = false;
};

}  // namespace sinsalign
