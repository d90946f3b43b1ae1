// Reading a log tick by tick, any format (docs/raw_log.md): the reader API of every command that
// reads a log (align/compare/fly --data, noise). One pass over one LineReader; each tick gives
// its time stamp, its increment and the cumulative reading since the start of the record
// (window), each computed once and exactly where the format allows it: counts and psins keep
// integer sums (cumulative = count × weight), increments and imu-text sum the increments as
// read by compensated summation. No allocation per row.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "io/log_text.hpp"
#include "sinsalign/core/numerics.hpp"
#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/readings.hpp"

namespace sinsalign::io {

/// The row formats of a log; `automatic` takes counts/increments from the header line and psins
/// from a first comment line naming PSINS.
enum class LogFormat { automatic, counts, increments, imu_text, psins };

/// n·T1 as the double nearest the decimal when T1 = 1/R for a whole R (0.103, not
/// 0.10300000000000001).
double tick_time(long n, double t1_s);

/// "counts" | "increments" | "auto" | "imu-text" | "psins" -> LogFormat; else InputError.
LogFormat parse_log_format(const std::string& name);
const char* log_format_name(LogFormat f);
/// The exact header line of a native format (without the newline); "" for the others.
const char* log_header(LogFormat f);

/// A window of the log, in its own time (s): the ticks whose middle lies in [from_s, to_s).
struct LogWindow {
    std::optional<double> from_s;
    std::optional<double> to_s;
};

/// Rebuilds cumulative readings from per-tick increments by compensated (Neumaier) summation:
/// the error stays at the rounding of one value however long the log, so the readings are those
/// of counts × weight to a few ulps.
class IncrementSum {
  public:
    void add(const Array6& increment) noexcept {
        neumaier_add6(sum_.data(), comp_.data(), increment.data());  // core/numerics.hpp
        value_ = sum_ + comp_;
    }
    /// The cumulative readings φ_1*, W_1* (rad, m/s) after the increments added so far.
    const Array6& value() const noexcept { return value_; }

  private:
    Array6 sum_ = Array6::Zero();
    Array6 comp_ = Array6::Zero();
    Array6 value_ = Array6::Zero();
};

/// What a reader needs besides the file.
struct LogSpec {
    LogFormat format = LogFormat::automatic;
    double t1_s = 0.0;
    PulseWeights pulses;  ///< counts format: the configuration's nominal weights
    /// The foreign formats (imu-text, psins): body axis i = sign[i] × the log's axis axis[i]
    /// (identity: the log's own axes). The native formats' rows are in body axes already.
    std::array<int, 3> axis{0, 1, 2};
    std::array<int, 3> sign{1, 1, 1};
    bool rates = false;  ///< imu-text rows of rad/s, m/s² (times t1_s)
    LogWindow window;
};

/// The three header rows of a psins log (the toolbox's imufile.m).
struct PsinsHeader {
    std::array<double, 6> attitude_velocity{};  ///< pitch, roll, yaw (deg), vE, vN, vU (m/s)
    double latitude_deg = 0.0;                  ///< geodetic
    double longitude_deg = 0.0;
    double height_m = 0.0;
    double t0_s = 0.0;
    double interval_ms = 0.0;
    double g_mps2 = 0.0;              ///< the g of the µg unit of the scale factors
    std::array<double, 6> scales{};   ///< gyro arcsec, accelerometer µg·s per count
    std::array<double, 6> weights{};  ///< the same in rad, m/s
    bool dither = false;              ///< a 7th column of time dither (µs)
    std::array<long, 3> lines{};      ///< line numbers of the three rows
};

struct LogTick {
    long row = 0;         ///< data row of the log: 1, 2, ...
    long index = 0;       ///< tick of the record (window): 1, 2, ...
    double time_s = 0.0;  ///< the log's own time stamp of the row (the end of its sample)
    Array6 increment = Array6::Zero();   ///< dθ (rad), dv (m/s) of the tick, body axes
    Array6 cumulative = Array6::Zero();  ///< φ*, W* since the start of the record, body axes
};

class LogTicks {
  public:
    /// Per row, the largest increment a sample can hold (rad, m/s): beyond it no sensor, but an
    /// overflowing sum; every sum downstream stays finite.
    static constexpr double kMaxAngle = 1e4;
    static constexpr double kMaxVelocity = 1e6;
    /// imu-text: a step may differ from T1 by this fraction (jitter), beyond 1.5 T1 it is a gap.
    static constexpr double kJitter = 0.01;
    static constexpr double kGap = 1.5;

    LogTicks(const std::string& path, const LogSpec& spec);

    /// The next tick of the window; false after its last one. Damage throws InputError
    /// "path:line: ...".
    bool next(LogTick& t) {
        return format_ == LogFormat::increments ? next_increments(t) : next_rows(t);
    }
    /// Reads the log again from its first row (two passes: --window auto); a seekable file only.
    void rewind(const LogWindow& window);

    LogFormat format() const noexcept { return format_; }
    const std::string& path() const noexcept { return lines_.path(); }
    long line() const noexcept { return lines_.line(); }
    /// Data rows read so far (inside the window or not).
    long rows() const noexcept { return row_; }
    const std::vector<LogMeta>& metadata() const noexcept { return meta_; }
    const PsinsHeader* psins() const noexcept {
        return format_ == LogFormat::psins ? &psins_ : nullptr;
    }
    /// The log's time of the first and of the last tick of the window read so far.
    double first_time_s() const noexcept { return first_time_; }
    double last_time_s() const noexcept { return last_time_; }
    [[noreturn]] void fail(long line, const std::string& what) const { lines_.fail(line, what); }

  private:
    void read_head();
    void read_native_head();
    void read_psins_head();
    void read_psins_row(const char* b, const char* e, int k);
    bool data_line(const char*& b, const char*& e);
    /// next() of the increments format: the row's numbers, its time, bounds and sums in one pass.
    bool next_increments(LogTick& t);
    /// next() of the other formats.
    bool next_rows(LogTick& t);
    [[noreturn, gnu::cold]] void empty_line() const;
    void parse_native(const char* b, const char* e);
    void parse_native_exactly(const char* b, const char* e);
    void parse_imu_text(const char* b, const char* e);
    void parse_imu_text_exactly(const char* b, const char* e);
    void parse_psins(const char* b, const char* e);
    void parse_psins_exactly(const char* b, const char* e);
    void psins_row_done();
    void check_native_time(double t);
    [[noreturn, gnu::cold]] void native_time_problem(double t) const;
    void check_text_time(double t);
    /// Every increment of the row within kMaxAngle, kMaxVelocity (the test of check_bounds()).
    static bool in_bounds(const Array6& inc) noexcept {
        const double angle = std::max({std::abs(inc[0]), std::abs(inc[1]), std::abs(inc[2])});
        const double velocity = std::max({std::abs(inc[3]), std::abs(inc[4]), std::abs(inc[5])});
        return angle <= kMaxAngle && velocity <= kMaxVelocity;
    }
    void check_bounds(const Array6& inc) const;
    void start_record();
    void set_window(const LogWindow& w);
    void make_tick(LogTick& t);

    LineReader lines_;
    LogSpec spec_;
    LogFormat format_ = LogFormat::automatic;
    std::vector<LogMeta> meta_;
    PsinsHeader psins_;
    bool header_seen_ = false;      ///< imu-text: the one header line before the first row
    int columns_ = 0;               ///< psins: 6 numbers per row, or 7 with the time dither
    double from_ = 0.0, to_ = 0.0;  ///< the window's bounds (±infinity: open)
    long row_ = 0, index_ = 0;
    double time_ = 0.0;  ///< the time stamp of the row just parsed
    double prev_time_ = 0.0;
    double first_time_ = 0.0, last_time_ = 0.0;
    std::int64_t dither_us_ = 0;  ///< psins: the time dither summed so far (µs)
    // the row just parsed, in the log's axes
    std::array<std::int64_t, 6> counts_{};  ///< counts: cumulative; psins: the row's counts
    std::array<double, 6> values_{};        ///< increments, imu-text: the row's increments
    // the record (window)
    std::array<std::int64_t, 6> base_{};     ///< counts: at the record's start; psins: running sum
    std::array<std::int64_t, 6> prev_{};     ///< counts: the previous row's
    std::array<std::int64_t, 6> running_{};  ///< psins: the counts summed over every row
    IncrementSum sum_;                       ///< increments, imu-text: the compensated sums
    FieldMemo memo_;                         ///< increments, imu-text: values by their text
    RowMemo rows_;                           ///< increments: a row's values by its text
    Array6 weights_ = Array6::Zero();        ///< counts, psins: per log axis
    bool started_ = false, ended_ = false;
};

}  // namespace sinsalign::io
