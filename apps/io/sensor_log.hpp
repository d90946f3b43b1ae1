// Raw sensor logs (docs/raw_log.md): the 1 kHz stream the sensors deliver, one CSV row per T1
// tick, either as the cumulative pulse counts of (5) or as per-tick increments in physical units.
// Writing and reading are both streaming: a run of any length keeps one fixed buffer in memory.
// A damaged log is refused with an InputError naming the file, the line and what was expected.
#pragma once

#include <cstdio>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "io/errors.hpp"
#include "io/log_ticks.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/estimator/log_checks.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::io {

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

/// What a simulation scenario's sensors read on average (its static model plus the sway's
/// second-order means), for the log checks of a log or of arrays aligned with it: a log that is
/// not of its sensors and attitude is refused against them ("scenario"); none for a
/// configuration without truth.
std::optional<ExpectedMeans> scenario_means(const Scenario& s);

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
    LogCheckThresholds thresholds = file_log_check_thresholds();  ///< messages name the keys
    /// --from/--to: the record is the rows of this window of the log's own time (s).
    LogWindow window;
    /// --window auto: the record is the longest stretch of at least kAutoWindowMin_s free of
    /// refused motion (LogChecker::longest_static_stretch), inside `window` when it is given.
    bool auto_window = false;
};

/// The shortest static stretch --window auto accepts (s).
inline constexpr double kAutoWindowMin_s = 120.0;

/// Which rows of a log were the record: JSON `log_window`.
struct LogWindowReport {
    double from_s = 0.0;  ///< the log's time stamps of the first and last rows used
    double to_s = 0.0;
    long rows = 0;
    std::string chosen = "whole";  ///< "auto", "given" (--from/--to) or "whole"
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
    LogWindowReport window;
    /// The timing the record was aligned with (a configuration without timing.duration_s takes
    /// it from the window).
    Timing timing;
};

/// Aligns on a logged stream: the site, timing and pulse weights come from the scenario, the
/// readings from the log at `path`. With truth (a simulation scenario) the truth and analytic
/// parts come from the scenario as in simulate_alignment(); without, the analytic solution is
/// that of the log's own means over the whole record. Without a window the log must hold exactly
/// the scenario's ticks_t1() rows (with one, the record is its first ticks_t1() rows; a
/// configuration without timing.duration_s takes the window's or the whole log's length); its
/// metadata lines (t1_s, pulse weights, latitude_deg, azimuth_deg, ticks, format), when present,
/// must match the scenario, and the physics checks (log_checks.hpp) must not refuse it, unless
/// options.force. Throws InputError at the first damage, before anything is returned. `report`
/// (optional) receives the checks and the warnings.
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
