// The seam of the alignment pipeline (docs/architecture.md): an alignment *method* is started
// from a coarse solution, stepped with the 20 Hz stream of prefiltered rates and accelerations
// (and, if it asks for them, with the 1 kHz increments), and asked for its estimate. The seed's
// Luenberger observers (30)-(38) are the first implementation (methods/luenberger.hpp).
//
// A method knows only what an onboard system knows: the site, the timing, the nominal pulse
// weights and its own design (AlignmentConfig). It never sees the simulation's truth.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string_view>

#include "sinsalign/core/earth.hpp"
#include "sinsalign/core/numerics.hpp"
#include "sinsalign/estimator/analytic.hpp"
#include "sinsalign/estimator/readings.hpp"

namespace sinsalign {

/// One sample of the 20 Hz stream (every T).
struct RateSample {
    long step = 0;       ///< n: this is the end of T step n (t = n T)
    double t_s = 0.0;    ///< n T
    double dt_s = 0.05;  ///< T
    Array6 rate;         ///< (9): Ω_1^Φ (rad/s), a_1^Φ (m/s²), the filtered stream
    Array6 rate_raw;     ///< (8): Ω_1^ПФ, a_1^ПФ, after the T1 filter only
};

/// What a method estimates. The components are the seed's: the attitude α̂(0) (44), the drift
/// projections on the meridian plane ε̂_x3, ε̂_y3 (45) (north and up, frame 3), and the vertical
/// accelerometer error Δâ_y0 (34).
struct MethodEstimate {
    Vec3 alpha_rad = Vec3::Zero();                         ///< (α̂_x, α̂_y, α̂_z)
    Eigen::Vector2d eps3_radps = Eigen::Vector2d::Zero();  ///< (ε̂_x3, ε̂_y3), rad/s
    double delta_ay0_mps2 = 0.0;                           ///< Δâ_y0, m/s²
    bool has_covariance = false;
    /// Covariance of (α_x, α_y, α_z, ε_x3, ε_y3, Δa_y0) in rad², (rad/s)², (m/s²)², when
    /// has_covariance.
    Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

/// How the pipeline treats a method's estimates after it has started.
enum class TimeLine {
    smooth_and_average,  ///< the seed's (39)-(43): χ filtered by (41), averaged over the window
    last_estimate,       ///< the estimate at the end of the record is the result
};

/// Which instant a method's attitude belongs to: the mean attitude of the record (the seed's
/// observers, kalman: the pipeline propagates it to the last sample for the hand-over), or the
/// last sample itself (i0, i0kf: the attitude integrated at T1 up to the end).
enum class AttitudeInstant {
    record_mean,
    last_sample,
};

/// An alignment method. Per-step rules (docs/architecture.md): start(), increment(), step() and
/// estimate() allocate nothing, throw nothing, do a fixed amount of work and are deterministic.
class AlignmentMethod {
  public:
    virtual ~AlignmentMethod() = default;

    /// The name the CLI and JSON use ("luenberger", "kalman", "i0").
    virtual std::string_view name() const noexcept = 0;
    virtual TimeLine time_line() const noexcept = 0;
    /// True if the method wants every 1 kHz increment (from t = 0, before start()).
    virtual bool wants_increments() const noexcept { return false; }
    virtual AttitudeInstant attitude_instant() const noexcept {
        return AttitudeInstant::record_mean;
    }

    /// One T1 tick's angle and velocity increments (rad, m/s, body), as read (count × nominal
    /// weight), called from the first tick on when wants_increments().
    virtual void increment(const Array6& /*delta*/) noexcept {}
    /// True if the method integrates the ib0 track (numerics.hpp) from the increments: then an
    /// Aligner advances one track per tick for all such methods and calls increment_with_ib0().
    virtual bool wants_ib0_track() const noexcept { return false; }
    /// increment() with the ib0 track already advanced by this tick's `delta` (the method's own
    /// track would be the same numbers).
    virtual void increment_with_ib0(const Array6& delta, const Ib0Track& /*track*/) noexcept {
        increment(delta);
    }
    /// Started at the design's start time from the coarse solution (the analytic solution of the
    /// mean rates (8) since coarse_from_s, or another coarse method's).
    virtual void start(const AnalyticSolution& coarse) noexcept = 0;
    /// One T step after start().
    virtual void step(const RateSample& s) noexcept = 0;
    /// The current estimate (χ of (39) for the seed's observers). The pipeline asks for it where
    /// it uses it: after every step for a smooth_and_average time line or when the history is
    /// kept, otherwise once, at the end (Aligner::result()).
    virtual MethodEstimate estimate() const noexcept = 0;

    /// A copy of the running method (values only; no pointers into anything else).
    virtual std::unique_ptr<AlignmentMethod> clone() const = 0;
};

}  // namespace sinsalign
