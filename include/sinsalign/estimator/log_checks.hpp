// Physics checks of a recorded log (issues 13, 20, 21; docs/raw_log.md "Checks"): is it a static
// pad at the configured site, did it move, do its gyros and accelerometers agree? Streaming:
// LogChecker takes the cumulative readings of each T1 tick (the same φ_1*, W_1* the pipeline
// gets) and keeps only per-window sums, at most kMaxWindows of them (longer records merge
// neighbours: the windows grow), so a log of any length costs 8 MB at most (240 bytes a window;
// a 10-minute record at 10 s windows, 14 kB).
// No I/O: finish() returns the numbers and the findings (at most kMaxFindings, the worst ones,
// and how many there were); the caller decides what to print and whether a refusal stands.
//
// Whole record: the mean specific force f̄ = W*(D)/D and the mean rate ω̄ = φ*(D)/D (exact: the
// cumulative readings start at zero at t = 0), checked against the site's g, the Earth rate Ω
// and the latitude they imply: sin(φ_geodetic) = (ω̄·f̄)/(|ω̄||f̄|); or, when the caller knows the
// means the sensors should give (a simulation scenario), against those.
// Motion: the mean cumulative reading of each window is compared with the next one's. Their
// difference, less the mean rate times the distance of the window centres, is the turn across
// the boundary (a triangular-weighted comparison: a zero-mean oscillation shorter than the window
// averages out, a step does not); the direction and size of the windows' mean specific force
// give the tilt and the force change across it. A rigid IMU's accelerometers see the tilts its
// gyros integrate: the change of the direction u of f̄ across a boundary is u × θ.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/readings.hpp"

namespace sinsalign {

/// How the messages name the configuration's entries. The estimator knows no file: these are
/// plain words; the CLI and the Python module give the keys of their scenario file
/// (io::file_log_check_thresholds), so that a message says which key to change.
struct LogCheckNames {
    std::string latitude = "the site's latitude (deg)";
    std::string geodetic_latitude = "the site's geodetic latitude (deg)";
    std::string height = "its height (m)";
    std::string t1 = "the sampling period T1";
    std::string accel_pulse = "the accelerometers' pulse weight";
    std::string gyro_pulse = "the gyros' pulse weight";
};

/// Thresholds of the checks (docs/raw_log.md gives the reasons; chosen on the real log
/// tests/data/lasergyro.imu: its static stretches pass, its turns between them are refused).
struct LogCheckThresholds {
    double window_s = 10.0;             ///< motion windows; physics needs >= 2 windows
    double gravity_warn_mps2 = 0.01;    ///< ||f̄| - g| beyond the record's uncertainty
    double gravity_refuse_mps2 = 0.05;  ///< beyond any accelerometer of a gyrocompassing IMU
    double earth_rate_rel = 0.2;  ///< ||ω̄|/Ω - 1| refused beyond this (degrees as radians)
    double latitude_warn_deg = 3.0;
    double latitude_refuse_deg = 10.0;
    double turn_floor_arcsec = 10.0;   ///< a turn across a window boundary: warning above
    double tilt_floor_arcsec = 60.0;   ///< a change of the specific force direction
    double force_floor_mps2 = 0.02;    ///< a change of the specific force magnitude
    double motion_factor = 6.0;        ///< ... and above this many medians of the record's own
    double turn_refuse_arcsec = 40.0;  ///< refused above max(this, motion_refuse_factor x median)
    double tilt_refuse_arcsec = 180.0;
    double force_refuse_mps2 = 0.1;
    double motion_refuse_factor = 15.0;
    double consistency_slope = 0.35;  ///< |slope - 1| of the accelerometers' tilt on u × θ
    double consistency_snr = 5.0;     ///< judged when the predicted tilts are this many residuals
    /// ... and when the accelerometers show this share of the predicted tilts' energy in any
    /// axes (the tilts explained by the best linear map of the turns over Σ |u × θ|²): turns of
    /// a gyro's own noise show none (a noisy gyro on a still pad: 1e-6), a rigid IMU or one with
    /// swapped axes all (the real log's rocking 0.70, 90" of wind 0.94)
    double consistency_seen = 0.25;
    /// The rigid-body test (check_rigid): a rigid IMU's specific force changes perpendicular to
    /// its turns, whatever its lever arm; refused when the record's mean of (f change · turn) is
    /// beyond rigid_z times its own scatter and beyond rigid_ratio of |f̄| times the mean turn².
    double rigid_z = 6.0;
    double rigid_ratio = 0.1;
    /// Its turns are detrended (a quadratic) over segments this many periods of the lowest
    /// frequency of the disturbance (3) long (the design's, [kalman]), so that (3) does not enter,
    /// in blocks of a 25th of a segment.
    double rigid_segment_periods = 0.125;
    /// A tilt (17) of the mean specific force, |β_x| or |β_z|, beyond this: refused, never forced
    /// (the seed's frames need y1 up; (17) gives an attitude 180° off for y1 down, a gimbal lock
    /// for y1 horizontal). The envelope's tilts are below 80°; 85° leaves its logs their noise.
    double mounting_deg = 85.0;
    /// The mean step of the log's time stamps against T1: refused beyond this fraction.
    double time_base_rel = 1e-3;
    /// A single tick's increment this many times the channel's typical change from tick to tick
    /// away from its quiet neighbours: a glitch (find_glitches). The real log's worst isolated
    /// tick is 8.4 times, its worst of any kind 28 times.
    double glitch_factor = 50.0;
    /// A channel's increment changing from one tick to the next by more than this many times the
    /// channel's typical largest change per window (the median over the windows), and by at least
    /// 20 pulses: a spike (one corrupt row, or a shock), refused in any record, on each of the six
    /// channels. The real log's worst window is 1.75 (accelerometers) and 2.2 (gyros) times its
    /// median in its static stretch, 8.5 over the whole log with its turns.
    double jump_factor = 50.0;
    LogCheckNames names;  ///< of the configuration's entries, in the messages
    /// A channel whose readings are all whole multiples of k >= 2 pulses while another of its
    /// triad reads single pulses: judged from this many non-zero readings of it (a chance of
    /// 2^-100 for a true single-pulse channel).
    long quantization_readings = 100;
};

/// The mean readings the sensors should give (a simulation scenario's static model): the
/// checks then compare the log's means with these instead of g and Ω alone.
struct ExpectedMeans {
    Vec3 specific_force_mps2 = Vec3::Zero();  ///< a_1^c, body
    Vec3 rate_radps = Vec3::Zero();           ///< Ω_1^c, body
    /// What the caller cannot put into the means exactly (a random sway's rectification, a
    /// bound), added to the record's own tolerance.
    double specific_force_allowance_mps2 = 0.0;
    double rate_allowance_radps = 0.0;
    /// The scenario's motion moves the sensors (a sway about a pivot at a lever arm): their
    /// accelerations are part of the specific force's turns, so the consistency check of a rigid
    /// IMU at the pivot warns instead of refusing.
    bool sensors_translate = false;
};

enum class Severity { note, warning, refusal };
const char* severity_name(Severity s);

/// One finding: a code ("gravity", "earth_rate", "latitude", "scenario", "turn", "tilt",
/// "force", "consistency", "rigid", "axes", "short_record", "mounting", "time_base",
/// "quantization", "spike"), a one-line message with the numbers, and for motion where and how
/// large.
struct LogFinding {
    Severity severity = Severity::note;
    std::string code;
    std::string message;
    double value = 0.0;      ///< the size (m/s², relative, deg, arcsec)
    double threshold = 0.0;  ///< the limit it was judged by
    double t_s = std::numeric_limits<double>::quiet_NaN();         ///< record time of a motion
    double log_time_s = std::numeric_limits<double>::quiet_NaN();  ///< the log's own time there
};

/// One window boundary of the motion check.
struct MotionSample {
    double t_s = 0.0;          ///< record time of the boundary (s from the start)
    double log_time_s = 0.0;   ///< the log's own time there
    double turn_arcsec = 0.0;  ///< |turn across the boundary| less the record's median turn
    double tilt_arcsec = 0.0;  ///< change of the direction of the windows' mean specific force
    double force_mps2 = 0.0;   ///< change of its magnitude
};

struct LogCheckResult {
    long ticks = 0;
    double duration_s = 0.0;
    Vec3 mean_specific_force_mps2 = Vec3::Zero();  ///< f̄, body frame
    Vec3 mean_rate_radps = Vec3::Zero();           ///< ω̄, body frame
    double specific_force_norm_mps2 = 0.0;
    double site_g_mps2 = 0.0;
    double specific_force_uncertainty_mps2 = 0.0;  ///< of |f̄| from the record's own scatter
    double rate_norm_radps = 0.0;
    double earth_rate_radps = 0.0;
    double rate_uncertainty_radps = 0.0;
    bool latitude_conclusive = false;  ///< ||ω̄| - Ω| small enough to judge the latitude
    double latitude_measured_rad = 0.0;  ///< geocentric, from the geodetic asin((ω̄·f̄)/(|ω̄||f̄|))
    double latitude_site_rad = 0.0;  ///< the configuration's (geocentric)
    double latitude_uncertainty_rad = 0.0;
    bool physics_checked = false;  ///< false for a record shorter than 2 windows
    long windows = 0;
    double window_s = 0.0;
    double turn_median_arcsec = 0.0, turn_threshold_arcsec = 0.0, turn_refusal_arcsec = 0.0;
    double tilt_median_arcsec = 0.0, tilt_threshold_arcsec = 0.0, tilt_refusal_arcsec = 0.0;
    double force_median_mps2 = 0.0, force_threshold_mps2 = 0.0, force_refusal_mps2 = 0.0;
    double largest_turn_arcsec = 0.0, largest_turn_at_s = 0.0;
    bool consistency_conclusive = false;  ///< enough motion to compare gyros and accelerometers
    double consistency_slope = 0.0;       ///< accelerometer tilts against u × θ (1: consistent)
    double consistency_snr = 0.0;         ///< predicted tilts / residual
    double consistency_seen = 0.0;        ///< tilts explained by any map of the turns / predicted
    /// The rigid-body test over the record: segments judged, the mean of the specific force's
    /// change along the turn over |f̄| times the mean turn² (0 for a rigid IMU), and that mean
    /// over its own standard error.
    long rigid_segments = 0;
    double rigid_ratio = 0.0;
    double rigid_z = 0.0;
    double y1_from_up_deg = 0.0;  ///< angle of body y1 from the mean specific force (up)
    double mean_step_s = 0.0;     ///< mean step of the log's time stamps (0: fewer than 2 rows)
    /// Per channel (gyros x, y, z, accelerometers x, y, z, body axes): the greatest common
    /// divisor of its readings in pulses (1: single pulses; 0: none non-zero or not whole
    /// pulses, see whole_pulses).
    std::array<long long, 6> pulse_divisor{};
    std::array<bool, 6> whole_pulses{};  ///< every reading of the channel a whole pulse count
    std::vector<MotionSample> samples;   ///< every window boundary
    std::vector<LogFinding> findings;    ///< the worst kMaxFindings, refusals first
    long findings_total = 0;             ///< how many there were

    bool refused() const;
    /// The worst refusal (the largest value over its threshold), or nullptr.
    const LogFinding* worst_refusal() const;
};

/// The longest stretch of a record free of refused motion, in ticks of the record.
struct StaticStretch {
    long first_tick = 0;  ///< 1-based, inclusive
    long last_tick = 0;
    double first_log_time_s = 0.0;  ///< the log's time of the first and last ticks
    double last_log_time_s = 0.0;
};

/// A single corrupt tick (find_glitches): one channel's increment far from both neighbours while
/// they agree with theirs. SI: rad for gyros, m/s for accelerometers.
struct LogGlitch {
    int channel = 0;  ///< 0-2 gyros x1, y1, z1; 3-5 accelerometers (body axes)
    long tick = 0;    ///< 1-based tick of the record
    double log_time_s = 0.0;
    double value = 0.0;                ///< the tick's increment
    double before = 0.0, after = 0.0;  ///< its neighbours'
    double typical = 0.0;              ///< the channel's typical change from tick to tick
    std::string message;               ///< one line with the numbers
};

class LogChecker {
  public:
    static constexpr std::size_t kMaxWindows = std::size_t{1} << 15;
    static constexpr std::size_t kMaxFindings = 12;

    explicit LogChecker(const AlignmentConfig& config, LogCheckThresholds th = {},
                        std::optional<ExpectedMeans> expected = std::nullopt);
    /// The cumulative readings after the next tick and the log's own time stamp of it (n·T1 for
    /// a log without one). No allocation except when a window closes.
    void add(const Array6& cumulative, double log_time_s);
    LogCheckResult finish() const;
    /// The longest stretch of at least min_s free of refused motion (each stretch judged again
    /// with its own medians), or none.
    std::optional<StaticStretch> longest_static_stretch(double min_s) const;
    const LogCheckThresholds& thresholds() const noexcept { return th_; }
    /// Also look for single corrupt ticks (before the first add()): --window auto's search, where
    /// a spike row would break the longest stretch and send the alignment to another one without
    /// a refusal. A few operations per tick more.
    void find_glitches() noexcept { glitches_on_ = n_ == 0; }
    /// The worst single-tick glitch: an increment more than glitch_factor times the channel's
    /// typical tick-to-tick change (the median over the windows of its mean) from the mean of its
    /// neighbours, which differ from their own neighbours by less than a tenth of that; or none.
    std::optional<LogGlitch> worst_glitch() const;

    struct Window {
        Array6 mean_cumulative;  ///< mean over the window's ticks
        double mean_tick = 0.0;  ///< mean tick number
        Array6 end_cumulative;   ///< at its last tick
        double start_log_time_s = 0.0, end_log_time_s = 0.0;
        long ticks = 0;
        Array6 mean_abs_step = Array6::Zero();  ///< of the increments (find_glitches only)
        /// Per channel, the largest |change of its increment| from one tick to the next.
        Array6 max_jump = Array6::Zero();
    };

    /// The record's largest change of one channel's increment from one tick to the next.
    struct Jump {
        long tick = 0;  ///< 1-based tick of the record: the change from tick - 1 to tick
        double log_time_s = 0.0, before_log_time_s = 0.0;  ///< the log's time of the two ticks
        double before = 0.0, value = 0.0;                  ///< the two increments (rad, m/s)
        double size = 0.0;                                 ///< |value - before|
    };

  private:
    Window open_window() const;  ///< the window being summed, as it stands
    void close_window();
    void merge_windows();
    void track_pulses(const Array6& increment) noexcept;  ///< the row's, cumulative - last_
    /// The row's increment changed on some channel by more than the open window's largest so far
    /// (rare: the per-row test is one comparison of six): the window's and the record's largest.
    /// Before advance() takes the row.
    void note_jump(const Array6& increment, double log_time_s) noexcept;
    /// Every row not taken by add()'s common case: a window's first or last row, a new largest
    /// jump, the pulses still tracked or the glitch search on.
    void add_row(const Array6& cumulative, double log_time_s);
    /// A block's turn (the gyros' cumulative at its middle) and mean specific force into the
    /// segment's sums; a full segment, detrended, into the record's (check_rigid).
    void close_block() noexcept;
    void close_segment() noexcept;
    /// The row's sums and last readings (both paths of add()).
    void advance(const Array6& cumulative, const Array6& increment, double log_time_s) noexcept;

    AlignmentConfig config_;
    LogCheckThresholds th_;
    std::optional<ExpectedMeans> expected_;
    long per_window_ = 1;
    long n_ = 0;
    Array6 sum_ = Array6::Zero();
    long in_window_ = 0;
    double window_start_time_ = 0.0;
    Array6 last_ = Array6::Zero();
    Array6 window_base_ = Array6::Zero();  ///< the reading before the open window: the last end
    double last_log_time_ = 0.0;
    double first_log_time_ = 0.0;
    std::vector<Window> windows_;
    // the quantization of each channel (track_pulses): open while some channel still reads
    // whole multiples of k >= 2 pulses (a few rows on a true log, then one test per row)
    Array6 per_pulse_ = Array6::Zero();  ///< 1 / pulse weight (0: no pulses configured)
    std::array<long long, 6> divisor_{};
    std::array<long, 6> nonzero_{};
    std::array<bool, 6> whole_{};
    bool pulses_open_ = false;
    // spike rows: each channel's change of its increment from one tick to the next
    Array6 last_increment_ = Array6::Zero();  ///< the last tick's increments
    Array6 window_jump_ = Array6::Zero();     ///< the open window's largest change per channel
    std::array<Jump, 6> worst_jump_{};        ///< the record's largest per channel
    // single corrupt ticks (find_glitches): the last five increments and the most isolated
    // deviation of each channel so far
    void track_glitches(const Array6& increment, double log_time_s) noexcept;
    bool glitches_on_ = false;
    std::array<Array6, 5> recent_{};
    std::array<double, 5> recent_time_{};
    Array6 abs_step_sum_ = Array6::Zero();  ///< of the open window
    std::array<LogGlitch, 6> isolated_{};
    std::array<double, 6> isolated_dev_{};
    // the rigid-body test: blocks of per_block_ rows (in_window_ from block_first_ to block_end_:
    // add()'s common case ends with the block, so the blocks cost nothing per row), segments of
    // segment_blocks_ blocks with their orthonormal polynomials of degree 0-2 (basis_, 3 per block)
    long per_block_ = 1;
    long block_first_ = 0;
    long block_end_ = 1;
    Array6 block_start_ = Array6::Zero();  ///< the cumulative before the block's first row
    long segment_blocks_ = 1;
    long skip_blocks_ = 0;  ///< of the gap before the next segment
    long in_segment_ = 0;
    std::vector<double> basis_;
    Array6 segment_ref_ = Array6::Zero();  ///< the segment's first block: small numbers
    Eigen::Matrix<double, 6, 3> segment_proj_ = Eigen::Matrix<double, 6, 3>::Zero();
    double segment_cross_ = 0.0, segment_turn_sq_ = 0.0;
    double cross_sum_ = 0.0, cross_sq_ = 0.0, turn_sq_ = 0.0;
    long segments_ = 0;
};

}  // namespace sinsalign
