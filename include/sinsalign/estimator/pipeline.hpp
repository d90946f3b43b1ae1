// The alignment pipeline (docs/architecture.md): 1 kHz readings → prefilter (6)-(10) → the
// 20 Hz stream of rates and accelerations → a method (method.hpp) → its estimate → the time
// line: the coarse start (the analytic solution (14)-(27) of the mean rates), and for the seed's
// observers the smoothing (39)-(41), the running mean (42)-(43) and the result (44)-(45).
//
// Estimator side: built from an AlignmentConfig alone; it never sees the simulation's truth.
// Per tick: no allocation (the history, when kept, is reserved for the whole run up front), no
// exception, fixed work.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sinsalign/estimator/allan.hpp"
#include "sinsalign/estimator/analytic.hpp"
#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/filters.hpp"
#include "sinsalign/estimator/method.hpp"
#include "sinsalign/estimator/noise_chain.hpp"
#include "sinsalign/estimator/prefilter.hpp"
#include "sinsalign/estimator/readings.hpp"
#include "sinsalign/estimator/sway_compensation.hpp"

namespace sinsalign {

/// χ of (39), extended by a sixth component: (α̂_x, α̂_y, α̂_z, ε̂_x5, ε̂_y5, Δâ_y0). The seed
/// smooths and averages five; Δâ_y0 gets the same treatment (docs/observers.md).
using Chi = Eigen::Array<double, 6, 1>;

/// One row of the 20 Hz history.
struct HistoryRow {
    double t_s = 0.0;
    Array6 rate;  ///< (9) outputs: Ω_1^Φ (rad/s), a_1^Φ (m/s²)
    Chi chi;      ///< the method's raw estimates (39)
    Chi chi_f;    ///< smoothed (40) (= chi for a method that is not averaged)
    Chi mean;     ///< running mean (42); zero before the window (= chi when not averaged)
    Eigen::Array<double, 6, 1> sigma = Eigen::Array<double, 6, 1>::Zero();  ///< √diag P, if any
    bool observing = false;
};

/// A method's result at the end of the record: (44)-(45) for the seed's observers.
/// The attitude at hand-over: the body's attitude at the record's last sample, when navigation
/// starts. For a method whose estimate is the record's mean attitude (AttitudeInstant::
/// record_mean) it is that attitude turned on by the body's measured motion from the mean to the
/// end (Aligner::result); for i0 and i0kf it is their estimate itself.
struct HandOver {
    double t_s = 0.0;                                                 ///< time of the last sample
    Quat q_0_1 = Quat::Identity();                                    ///< frame 0 → body at t_s
    AttitudeInstant estimate_instant = AttitudeInstant::record_mean;  ///< of alpha_rad, q_0_1
    bool propagated = false;  ///< turned on from the mean by the measured increments
};

struct AlignmentEstimate {
    std::string method;           ///< the method's name
    Vec3 alpha_rad;               ///< α̂(0) = (m_χ1, m_χ2, m_χ3) (44)
    Quat q_0_1;                   ///< M_α = M_αy ∘ M_αz ∘ M_αx (44; printed order reversed)
    Vec3 eps3_radps;              ///< ε̂_3 = (m_χ4, m_χ5, 0) (45)
    Vec3 eps0_radps;              ///< ε̂_0 (45)
    Vec3 eps1_radps;              ///< ε̂_1 = M̃_α ∘ ε̂_0 ∘ M_α (45)
    double delta_ay0_mps2 = 0.0;  ///< Δâ_y0, averaged like χ (34)
    AnalyticSolution coarse;      ///< the coarse start of the method
    long averaged_steps = 0;      ///< T steps in the running mean (0 for a last-estimate method)
    bool has_covariance = false;
    Eigen::Matrix<double, 6, 6> covariance =
        Eigen::Matrix<double, 6, 6>::Zero();  ///< see MethodEstimate
    HandOver hand_over;
    /// The readings' noise measured on the record (Aligner::measure_noise): each channel's Allan
    /// fit (allan.hpp) and the terms taken from it; none when not measured.
    bool noise_measured = false;
    std::array<NoiseFit, 6> noise_fit{};
    ReadingNoise noise{};
    /// For the seed's observers and i0 (no covariance of their own), when the noise was
    /// measured and every gyro fits the noise model: the random part of their result's
    /// covariance from that noise, through the chain model (noise_chain.hpp) or i0's fit model
    /// (methods/i0.hpp). Otherwise noise_sigma_note says why there is none.
    bool has_noise_covariance = false;
    std::string noise_sigma_note;
    Eigen::Matrix<double, 6, 6> noise_covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

/// The pipeline on any source of per-tick cumulative readings. It runs one method, or several
/// side by side on the same readings (`compare`): the prefilter (6)-(10), the compensated chain
/// and the coarse start are shared; each method has its own time line state (a *track*).
/// Copyable (the methods are cloned) and movable; nothing in it points into another object.
class Aligner {
  public:
    /// The pipeline with the method registered under `method` (methods/registry.hpp); throws
    /// std::invalid_argument for an unknown name.
    explicit Aligner(const AlignmentConfig& config, std::string_view method = "luenberger");
    /// Several registered methods on the same readings (at least one).
    Aligner(const AlignmentConfig& config, const std::vector<std::string>& methods);
    /// The pipeline with a method built by the caller.
    Aligner(const AlignmentConfig& config, std::unique_ptr<AlignmentMethod> method);
    Aligner(const Aligner& other);
    Aligner& operator=(const Aligner& other);
    Aligner(Aligner&&) noexcept = default;
    Aligner& operator=(Aligner&&) noexcept = default;
    ~Aligner() = default;

    /// Feeds the cumulative readings (φ_1*, W_1* in rad and m/s, = counts × nominal weights) at
    /// the end of T1 tick n (n = 1, 2, ...). Returns true when a T step completed.
    bool tick(const Array6& cumulative) noexcept;
    /// Feeds cumulative pulse counts (converted with the nominal weights).
    bool tick(const PulseCounts& counts) noexcept;
    /// True when the readings reach nothing but the prefilter (6): no sway compensator, no
    /// method that reads the increments. Then tick_prefiltered() may replace tick().
    bool accepts_prefiltered() const noexcept { return !compensator_ && !increments_; }
    /// `ticks` T1 ticks whose readings a caller has run through the filter (6) itself, `y_t1`
    /// its output at the last of them (the lock-step Monte Carlo batch); only when
    /// accepts_prefiltered(), and at most up to the next T step. Returns true when a T step
    /// completed. The same numbers as `ticks` calls of tick().
    bool tick_prefiltered(const Array6& y_t1, int ticks) noexcept;

    /// After the last tick: the result of method `i` (0 = the first).
    AlignmentEstimate result(std::size_t i = 0) const;
    std::size_t method_count() const noexcept { return tracks_.size(); }
    /// Keeps the 20 Hz history of every method from now on (reserved here for the whole run).
    void keep_history();
    /// Measures the readings' noise from now on: the overlapping Allan variance of each channel's
    /// raw increments over each step T (the cumulative readings' differences, before any
    /// filter), fitted in result() (allan.hpp; docs/methods.md, "σ of every method"). Per T
    /// step 6 accumulator updates. Not on the tick_prefiltered() path.
    void measure_noise();
    const std::vector<HistoryRow>& history(std::size_t i = 0) const noexcept {
        return tracks_[i].history;
    }
    std::vector<HistoryRow> take_history(std::size_t i = 0) noexcept {
        return std::move(tracks_[i].history);
    }

    const AlignmentConfig& config() const noexcept { return config_; }
    const Site& site() const noexcept { return site_; }
    const SeedFilters& filters() const noexcept { return filters_; }
    const Prefilter& prefilter() const noexcept { return pre_; }
    const AlignmentMethod& method(std::size_t i = 0) const noexcept { return *tracks_[i].method; }
    const ResolvedTimeLine& time_line() const noexcept { return time_line_; }
    long steps() const noexcept { return pre_.steps(); }
    long ticks() const noexcept { return ticks_; }

  private:
    /// One method's time line: smoothing (40)-(41) and the running mean (42)-(43) of its χ.
    struct Track {
        std::unique_ptr<AlignmentMethod> method;
        bool averaged = true;
        bool increments = false;  ///< method->wants_increments()
        bool ib0 = false;         ///< fed from the shared ib0 track (increment_with_ib0)
        IirFilter<6> f_chi;
        RunningMean<6> mean;
        Chi chi = Chi::Zero();
        MethodEstimate last{};
        /// Stepped since `last` was asked: a last-estimate track is asked for its estimate only
        /// where it is used (result(), the history), not at every step.
        bool stale = false;
        std::vector<HistoryRow> history;
    };

    void add_track(std::unique_ptr<AlignmentMethod> method);
    /// tick() with the compensated chain or the 1 kHz increments (kept off the plain path).
    [[gnu::noinline]] bool tick_with_extras(const Array6& reading) noexcept;
    void t_step() noexcept;
    /// result()'s noise part: the fits of the measured noise and, for a method without a
    /// covariance, the covariance from them (AlignmentEstimate::noise_covariance): the chain
    /// model for the seed's observers, the fit's own model for i0 (i0_noise_covariance).
    void add_noise_covariance(AlignmentEstimate& f, const Track& k) const;
    /// The six channels' fits of the measured noise, fitted once per record length and shared by
    /// every method's result() (compare asks for four).
    const std::array<NoiseFit, 6>& measured_noise_fits() const;
    /// For a method with a covariance (kalman, i0kf): when the record's measured white noise is
    /// more than twice what its design assumes, the covariance raised to the information bound
    /// of the measured noise, and noise_sigma_note saying so.
    void check_design_noise(AlignmentEstimate& f) const;
    /// The body's turn (body axes, rad) from its mean attitude over the window from step `from`
    /// to its attitude at the last step: the residual at the end of a straight-line fit of the
    /// cumulative T1-filtered gyro angles (Earth rate and drifts are the line).
    Vec3 turn_from_mean(int window) const noexcept;
    void step_track(Track& k, const RateSample& sample) noexcept;
    void refresh_chi(Track& k, long step) noexcept;
    void record(Track& k, const Array6& rate) noexcept;

    AlignmentConfig config_;
    Site site_;
    ResolvedTimeLine time_line_;
    SeedFilters filters_;
    Prefilter pre_;
    std::vector<Track> tracks_;  ///< fixed after construction
    bool increments_ = false;    ///< some method wants the 1 kHz increments
    /// Two or more methods read the ib0 track: it is integrated once here for all of them.
    bool shared_ib0_ = false;
    Ib0Track ib0_;
    RunningMean<6> coarse_mean_;
    Array6 weights_;
    Array6 previous_ = Array6::Zero();
    long coarse_from_step_ = 0, start_step_ = 0, average_from_step_ = 0;
    long ticks_ = 0;
    bool observing_ = false;
    AnalyticSolution coarse_{};
    bool keep_history_ = false;
    std::optional<std::array<AllanAccumulator, 6>> noise_;
    Array6 noise_reading_ = Array6::Zero(), noise_previous_ = Array6::Zero();  ///< raw, at T
    mutable std::optional<std::array<NoiseFit, 6>> noise_fits_;  ///< measured_noise_fits()
    mutable std::int64_t noise_fits_ticks_ = -1;                 ///< ... at this many samples
    Array6 coarse_readings_ = Array6::Zero();  ///< the coarse mean (Ω_1, a_1) at the start
    /// Line-fit sums of the cumulative gyro angles φ (T Σ (8)) over two windows: from the
    /// method's start and from the averaging start: Σ1, Σt, Σt², Σφ, Σtφ (t from the window start).
    struct LineSums {
        double n = 0.0, t = 0.0, tt = 0.0;
        Vec3 phi = Vec3::Zero(), t_phi = Vec3::Zero();
    };
    LineSums line_[2]{};
    Vec3 phi_ = Vec3::Zero();
    /// The compensated chain (config.compensate_sway, docs/sway.md): the readings turned into
    /// the frame D before everything else; the result turned back to the mean body attitude.
    std::optional<SwayCompensator> compensator_;
    Array6 raw_previous_ = Array6::Zero();
};

/// The one run path: feeds `source` to `aligner` until the source ends or `max_ticks` ticks are
/// read (max_ticks < 0: no limit). Returns the number of ticks read. `Source` is any type with
/// `bool next(Array6&)`: a concrete (final) source is called directly, without a virtual call
/// per tick; ReadingSource& takes any source at run time.
template <class Source>
long run_pipeline(Aligner& aligner, Source& source, long max_ticks) {
    Array6 cumulative;
    long n = 0;
    while ((max_ticks < 0 || n < max_ticks) && source.next(cumulative)) {
        aligner.tick(cumulative);
        ++n;
    }
    return n;
}

}  // namespace sinsalign
