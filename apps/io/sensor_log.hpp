// Raw sensor logs (docs/raw_log.md): the 1 kHz stream the sensors deliver, one CSV row per T1
// tick, either as the cumulative pulse counts of (5) or as per-tick increments in physical units.
// Writing and reading are both streaming: a run of any length keeps one fixed buffer in memory.
// A damaged log is refused with an InputError naming the file, the line and what was expected.
#pragma once

#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include "io/errors.hpp"
#include "sinsalign/estimator/log_checks.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::io {

/// The row formats of a raw log; `automatic` (reading only) takes the format from the header.
/// `imu_text` (reading only, io/imu_text.hpp): a foreign IMU's rows "time dθ dv" without a
/// header, any start time, axes mapped by the scenario's [imu] table.
enum class LogFormat { automatic, counts, increments, imu_text };

/// "counts" | "increments" | "auto" | "imu-text" -> LogFormat; anything else throws InputError.
LogFormat parse_log_format(const std::string& name);
/// The name parse_log_format() accepts.
const char* log_format_name(LogFormat f);
/// The exact header line of a format (without the newline); `automatic` has none.
const char* log_header(LogFormat f);

/// Streaming writer of a raw log: the '#' comment lines and the header on construction, then one
/// row per call of write(), buffered and passed to the stream in large blocks. Times are written
/// as n·T1 and doubles in their shortest round-trip form (std::to_chars), so reading gives back
/// the same doubles.
class LogWriter {
  public:
    /// `format` is counts or increments; `scenario_name` goes into a comment line.
    LogWriter(std::ostream& os, LogFormat format, const Scenario& s,
              const std::string& scenario_name);
    ~LogWriter();
    LogWriter(const LogWriter&) = delete;
    LogWriter& operator=(const LogWriter&) = delete;

    /// The cumulative counts at the end of the next tick (n = 1, 2, ...). In the increments
    /// format the row holds (counts − previous counts) × nominal weight.
    void write(const PulseCounts& counts);
    /// Passes everything buffered to the stream (also done by the destructor).
    void flush();
    long ticks() const noexcept { return n_; }

  private:
    std::ostream& os_;
    LogFormat format_;
    double t1_s_;
    Array6 weights_;
    PulseCounts prev_{};
    long n_ = 0;
    std::vector<char> buf_;
    std::size_t used_ = 0;
};

/// A `# key = value` comment line before the header.
struct LogMeta {
    std::string key;
    std::string value;
    long line = 0;
};

/// Streaming reader: one row per next(), parsed with std::from_chars from a fixed 1 MiB buffer.
/// Bounded on any input (a device such as /dev/zero included): a line is at most 16 KiB and the
/// header comes within the first 1000 lines; align_from_log() reads at most ticks_t1() + 1 rows.
/// Every row is checked: exactly 7 fields, each a number (an integer in the counts format, a
/// finite double otherwise), time equal to n·T1 within 1e-6·T1 for the n-th row (a gap, a repeat
/// or a step back is named as such), and a newline at the end of the last line (a log cut short
/// in the middle of a row). Damage throws InputError "path:line: what: expected ...".
class LogReader {
  public:
    /// Opens the log, reads the comment lines and the header. `format` automatic takes the
    /// format from the header; a named format must match it.
    LogReader(const std::string& path, LogFormat format, double t1_s);
    ~LogReader();
    LogReader(const LogReader&) = delete;
    LogReader& operator=(const LogReader&) = delete;

    /// Reads the next row; false at the end of the file.
    bool next();

    LogFormat format() const noexcept { return format_; }
    const std::string& path() const noexcept { return path_; }
    /// Rows read so far: the tick number n of the current row (its time is n·T1).
    long tick() const noexcept { return n_; }
    /// Line number of the current row (after the end: of the last line).
    long line() const noexcept { return line_; }
    double t_s() const noexcept { return t_s_; }
    /// The current row's cumulative counts (counts format).
    const PulseCounts& counts() const noexcept { return counts_; }
    /// The current row's increments dθ (rad), dv (m/s) (increments format).
    const Array6& increments() const noexcept { return inc_; }
    /// The `# key = value` lines before the header.
    const std::vector<LogMeta>& metadata() const noexcept { return meta_; }

    /// Throws InputError "path:line: what".
    [[noreturn]] void fail(long line, const std::string& what) const;

  private:
    bool read_line(const char*& begin, const char*& end);
    [[noreturn]] void too_long() const;
    void read_header(LogFormat requested);
    void parse_row(const char* b, const char* e);
    void check_time();

    std::string path_;
    std::FILE* file_ = nullptr;
    LogFormat format_ = LogFormat::automatic;
    double t1_s_;
    std::vector<char> buf_;
    std::size_t pos_ = 0, end_ = 0;
    bool eof_ = false;
    long line_ = 0;
    long n_ = 0;
    double t_s_ = 0.0;       ///< time of the last row that passed the check
    double t_s_next_ = 0.0;  ///< time of the row being parsed
    PulseCounts counts_{};
    Array6 inc_ = Array6::Zero();
    std::vector<LogMeta> meta_;
};

/// Rebuilds cumulative readings from per-tick increments by compensated (Neumaier) summation:
/// the error stays at the rounding of one value however long the log, so the readings are those
/// of counts × weight to a few ulps.
class IncrementSum {
  public:
    void add(const Array6& increment) noexcept;
    /// The cumulative readings φ_1*, W_1* (rad, m/s) after the increments added so far.
    const Array6& value() const noexcept { return value_; }

  private:
    Array6 sum_ = Array6::Zero();
    Array6 comp_ = Array6::Zero();
    Array6 value_ = Array6::Zero();
};

/// The one run path's source for a log (pipeline.hpp: run_pipeline): each row as cumulative
/// readings (counts × the configuration's nominal weights, or the increments summed). The log
/// must hold exactly the configuration's ticks_t1() rows: a short log or a row beyond the end
/// throws InputError naming the line.
class LogSource final : public ReadingSource {
  public:
    LogSource(LogReader& reader, const AlignmentConfig& config);
    bool next(Array6& cumulative) override;

  private:
    LogReader& r_;  ///< outlives this source (the caller holds both)
    double t1_s_, duration_s_;
    long ticks_;
    Array6 weights_;
    IncrementSum sum_;
};

/// Forwards a source's readings and feeds each tick, with its time stamp from `stamp()`, to the
/// log checks (log_checks.hpp): the checks of `align --data`, for logs and for arrays alike.
template <class Stamp>
class CheckedSource final : public ReadingSource {
  public:
    CheckedSource(ReadingSource& inner, LogChecker& checker, Stamp stamp)
        : inner_(inner), checker_(checker), stamp_(stamp) {}
    bool next(Array6& cumulative) override {
        if (!inner_.next(cumulative)) return false;
        checker_.add(cumulative, stamp_());
        return true;
    }

  private:
    ReadingSource& inner_;  ///< outlives this source (the caller holds both)
    LogChecker& checker_;
    Stamp stamp_;
};

/// Simulates the scenario like simulate_alignment() (the same numbers, bit for bit) and writes
/// every tick's counts to `log` as they are produced.
AlignmentRun simulate_with_log(const Scenario& s, LogWriter& log, const RunOptions& o = {});

/// `sinsalign simulate --raw OUT`: writes the raw log of the scenario to `out` atomically (no
/// file on failure; "-" is standard output) while simulating, and returns the run.
AlignmentRun write_raw_log(const Scenario& s, const std::string& scenario_name,
                           const std::string& out, LogFormat format, const RunOptions& o = {});

/// How a log is read and judged.
struct LogOptions {
    LogFormat format = LogFormat::automatic;
    /// Metadata that disagrees with the scenario and physics refusals (not a static pad at the
    /// site) become warnings instead of errors. Damage (a bad row, a gap) is never forced.
    bool force = false;
    LogCheckThresholds thresholds;
};

/// What a run on a log found besides the alignment.
struct LogReport {
    LogFormat format = LogFormat::automatic;  ///< the format read
    std::vector<LogMeta> metadata;
    LogCheckResult checks;
    /// One line each ("path: ..."), for standard error: the checks' warnings and the metadata
    /// mismatches and refusals that --force let through.
    std::vector<std::string> warnings;
    double first_time_s = 0.0;  ///< the log's own time stamps of the first and last rows
    double last_time_s = 0.0;
};

/// Aligns on a logged stream: the site, timing and pulse weights come from the scenario, the
/// readings from the log at `path`. With truth (a simulation scenario) the truth and analytic
/// parts come from the scenario as in simulate_alignment(); without, the analytic solution is
/// that of the log's own means over the whole record. The log must hold exactly the scenario's
/// ticks_t1() rows; its metadata lines (t1_s, pulse weights, latitude_deg, azimuth_deg, ticks,
/// format), when present, must match the scenario, and the physics checks (log_checks.hpp) must
/// not refuse it, unless options.force. Throws InputError at the first damage, before anything
/// is returned. `report` (optional) receives the checks and the warnings.
AlignmentRun align_from_log(const Scenario& s, const std::string& path, const LogOptions& options,
                            const RunOptions& o = {}, LogReport* report = nullptr);
/// The same with the default options of `format` (no --force); warnings are dropped.
AlignmentRun align_from_log(const Scenario& s, const std::string& path, LogFormat format,
                            const RunOptions& o = {});

/// The metadata lines of a log checked against the scenario: a key that disagrees throws
/// InputError "path:line: key = value: the scenario's ... gives ...", or with `force` adds that
/// line to `warnings`. `format` is the format the rows are in (for the `format` key).
void check_log_metadata(const std::string& path, const std::vector<LogMeta>& meta, LogFormat format,
                        const Scenario& s, bool force, std::vector<std::string>& warnings);

}  // namespace sinsalign::io
