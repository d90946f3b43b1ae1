#include "io/sensor_log.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "io/output.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/sensor.hpp"
#include "sinsalign/sim/sway.hpp"

namespace sinsalign::io {

namespace {

constexpr std::size_t kWriteBuffer = std::size_t{1} << 18;  // 256 KiB
constexpr std::size_t kMaxRow = 7 * 32;                     // 7 fields of at most 25 chars + ','
/// Metadata lines must give the scenario's weights and T1 to this relative tolerance.
constexpr double kMetaTol = 1e-9;

std::string num(double v) { return shortest(v); }

/// An angle of the scenario in degrees to 15 digits: 30, not 29.999999999999996 (the metadata
/// check allows 1e-9 relative).
std::string degrees(double rad) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.15g", units::rad_to_deg(rad));
    return buf;
}

bool parse_double(const std::string& text, double& v) {
    const char* b = text.data();
    const char* e = b + text.size();
    trim_blanks(b, e);
    return parse_real(b, e, v) == NumberError::none;
}

}  // namespace

// --- writer -----------------------------------------------------------------------------------

LogWriter::LogWriter(std::ostream& os, LogFormat format, const Scenario& s,
                     const std::string& scenario_name)
    : os_(os), format_(format), t1_s_(s.timing.sample_period_s), buf_(kWriteBuffer) {
    if (format != LogFormat::counts && format != LogFormat::increments)
        throw InputError("raw log format: expected counts or increments");
    for (int i = 0; i < 3; ++i) {
        weights_[i] = s.pulses.gyro_rad;
        weights_[3 + i] = s.pulses.accel_mps;
    }
    std::string name = scenario_name;
    std::replace_if(
        name.begin(), name.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
    os_ << "# sinsalign raw sensor log (docs/raw_log.md): one row per T1 tick, t_s = n*t1_s\n"
        << "# scenario = " << name << '\n'
        << "# format = " << log_format_name(format) << '\n'
        << "# latitude_deg = " << degrees(s.latitude_rad) << '\n'
        << "# azimuth_deg = " << degrees(s.azimuth_rad) << '\n'
        << "# t1_s = " << num(s.timing.sample_period_s) << '\n'
        << "# gyro_pulse_rad = " << num(s.pulses.gyro_rad) << '\n'
        << "# accel_pulse_mps = " << num(s.pulses.accel_mps) << '\n'
        << "# ticks = " << s.timing.ticks_t1() << '\n'
        << log_header(format) << '\n';
}

LogWriter::~LogWriter() {
    try {
        flush();
    } catch (...) {  // the stream's own state reports the failure
    }
}

void LogWriter::write(const PulseCounts& counts) {
    if (buf_.size() - used_ < kMaxRow) flush();
    char* p = buf_.data() + used_;
    char* const end = buf_.data() + buf_.size();
    ++n_;
    p = std::to_chars(p, end, tick_time(n_, t1_s_)).ptr;
    if (format_ == LogFormat::counts) {
        for (std::size_t i = 0; i < 6; ++i) {
            *p++ = ',';
            p = std::to_chars(p, end, counts[i]).ptr;
        }
    } else {
        for (std::size_t i = 0; i < 6; ++i) {
            *p++ = ',';
            const double inc =
                static_cast<double>(counts[i] - prev_[i]) * weights_[static_cast<int>(i)];
            p = std::to_chars(p, end, inc).ptr;
        }
        prev_ = counts;
    }
    *p++ = '\n';
    used_ = static_cast<std::size_t>(p - buf_.data());
}

void LogWriter::flush() {
    if (used_ > 0) os_.write(buf_.data(), static_cast<std::streamsize>(used_));
    used_ = 0;
    os_.flush();
    if (!os_) throw InputError("raw log: write failed");  // a full disk: stop the run here
}

// --- runs: every one through run_pipeline (pipeline.hpp) -------------------------------------

namespace {

/// The simulated sensors, each tick's counts also written to the log.
class LoggedSimulation final : public ReadingSource {
  public:
    LoggedSimulation(SensorSimulator sim, LogWriter& log) : sim_(std::move(sim)), log_(log) {}
    bool next(Array6& cumulative) override {
        log_.write(sim_.next());
        sim_.reading(cumulative);
        return true;
    }

  private:
    SensorSimulator sim_;
    LogWriter& log_;  ///< outlives this source (both live in simulate_with_log's caller's scope)
};

}  // namespace

AlignmentRun simulate_with_log(const Scenario& s, LogWriter& log, const RunOptions& o) {
    AlignmentRun run = static_run(s);
    LoggedSimulation source(make_sensors(s, run.truth, o.seed, o.run_index), log);
    Aligner aligner(s.config(), o.method);
    if (o.keep_history) aligner.keep_history();
    if (o.measure_noise) aligner.measure_noise();
    run_pipeline(aligner, source, s.timing.ticks_t1());
    log.flush();
    run.filter = aligner.result();
    run.history = aligner.take_history();
    return run;
}

AlignmentRun write_raw_log(const Scenario& s, const std::string& scenario_name,
                           const std::string& out, LogFormat format, const RunOptions& o) {
    if (format != LogFormat::counts && format != LogFormat::increments)
        throw InputError(out + ": raw log format: expected counts or increments");
    AlignmentRun run;
    write_file_atomically(out, [&](std::ostream& os) {
        LogWriter w(os, format, s, scenario_name);
        run = simulate_with_log(s, w, o);
        if (!os) throw InputError(out + ": write failed");
    });
    return run;
}

namespace {

/// The checks of check_log_metadata: a key of the log's metadata against the scenario's value;
/// a mismatch refused (or, with --force, a warning).
struct MetaCheck {
    const std::string& path;
    bool force;
    std::vector<std::string>& warnings;

    std::string where(long line) const {
        return line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
    }
    void mismatch(const LogMeta& m, const std::string& what) const {
        if (!force) throw InputError(where(m.line) + what + " (--force to align it anyway)");
        warnings.push_back(where(m.line) + what + "; aligned anyway (--force)");
    }
    double value_of(const LogMeta& m, const char* unit) const {
        double v = 0.0;
        if (!parse_double(m.value, v))
            throw InputError(where(m.line) + m.key + " = '" + m.value +
                             "': expected a finite number (" + unit + ")");
        return v;
    }
    /// A sensor's key (t1_s, a pulse weight) against the scenario's `source`.
    void sensor(const LogMeta& m, double want, const std::string& source, const char* unit) const {
        const double v = value_of(m, unit);
        if (std::abs(v - want) > kMetaTol * std::abs(want))
            mismatch(m, m.key + " = " + m.value + ": the scenario's " + source + " gives " +
                            num(want) + " " + unit + "; expected a log of this scenario's sensors");
    }
    /// The site's latitude_deg or azimuth_deg (`wrap`: modulo 360 deg) against site.<key>.
    void site_angle(const LogMeta& m, double want_rad, bool wrap) const {
        const double v = value_of(m, "deg");
        const double want = units::rad_to_deg(want_rad);
        const double d = wrap ? std::remainder(v - want, 360.0) : v - want;
        if (std::abs(d) > kMetaTol * std::max(1.0, std::abs(want))) {
            char buf[40];  // the scenario's value as the file wrote it
            std::snprintf(buf, sizeof buf, "%.12g", want);
            mismatch(m, m.key + " = " + m.value + ": the scenario's site." + m.key + " = " + buf +
                            " deg; expected a log recorded at this site");
        }
    }
};

}  // namespace

void check_log_metadata(const std::string& path, const std::vector<LogMeta>& meta, LogFormat format,
                        const Scenario& s, bool force, std::vector<std::string>& warnings) {
    const MetaCheck c{path, force, warnings};
    for (const LogMeta& m : meta) {
        if (m.key == "t1_s") {
            c.sensor(m, s.timing.sample_period_s, "timing.t1_s", "s");
        } else if (m.key == "gyro_pulse_rad") {
            c.sensor(m, s.pulses.gyro_rad, "gyro.quantum_arcsec", "rad");
        } else if (m.key == "accel_pulse_mps") {
            c.sensor(m, s.pulses.accel_mps, "accel.quantum_mps", "m/s");
        } else if (m.key == "latitude_deg") {
            c.site_angle(m, s.latitude_rad, false);
        } else if (m.key == "azimuth_deg") {
            c.site_angle(m, s.azimuth_rad, true);
        } else if (m.key == "ticks") {
            const long want = s.timing.ticks_t1();
            if (m.value != std::to_string(want))
                throw InputError(c.where(m.line) + "ticks = " + m.value + ": expected " +
                                 std::to_string(want) +
                                 " (timing.duration_s = " + num(s.timing.duration_s) +
                                 " s of t1_s = " + num(s.timing.sample_period_s) + " s)");
        } else if (m.key == "format") {
            if (m.value != log_format_name(format))
                throw InputError(c.where(m.line) + "format = " + m.value +
                                 ": the rows are in the " + log_format_name(format) +
                                 " format; expected " + log_format_name(format));
        }
    }
}

namespace {

/// The run's source over a log: each tick's cumulative readings (log_ticks.hpp), also fed to the
/// log checks with the log's time stamp; exactly `ticks` of them (a short log or a row beyond
/// the end is refused naming the line).
class LogRecordSource final : public ReadingSource {
  public:
    LogRecordSource(LogTicks& ticks, LogChecker& checker, const Timing& timing, bool exact_end)
        : ticks_(ticks),
          checker_(checker),
          timing_(timing),
          n_(timing.ticks_t1()),
          exact_end_(exact_end) {}
    bool next(Array6& cumulative) override {
        if (tick_.index >= n_) {
            if (exact_end_ && ticks_.next(tick_)) beyond_end();
            return false;
        }
        if (!ticks_.next(tick_)) ended_early();
        checker_.add(tick_.cumulative, tick_.time_s);
        cumulative = tick_.cumulative;
        return true;
    }
    const LogTick& last() const noexcept { return tick_; }

  private:
    [[noreturn]] void beyond_end() const {
        const std::string end = std::to_string(n_) + " rows, up to " + (native() ? "t_s = " : "") +
                                "timing.duration_s = " + num(timing_.duration_s) + " s";
        ticks_.fail(ticks_.line(), "row " + std::to_string(tick_.index) + " (" +
                                       (native() ? "t_s" : "time") + " = " + num(tick_.time_s) +
                                       ") is beyond the scenario's end: expected " + end +
                                       "; set timing.duration_s to the length to use");
    }
    [[noreturn]] void ended_early() const {
        const std::string n = std::to_string(tick_.index);
        ticks_.fail(
            ticks_.line() + 1,
            native()
                ? "the log ends after " + n +
                      " rows (t_s = " + num(tick_time(tick_.index, timing_.sample_period_s)) +
                      "): expected " + std::to_string(n_) +
                      " rows, up to t_s = timing.duration_s = " + num(timing_.duration_s) + " s"
                : "the log ends after " + n + " rows: expected " + std::to_string(n_) +
                      " rows = timing.duration_s = " + num(timing_.duration_s) +
                      " s of t1_s = " + num(timing_.sample_period_s) + " s");
    }
    bool native() const {
        return ticks_.format() == LogFormat::counts || ticks_.format() == LogFormat::increments;
    }

    LogTicks& ticks_;
    LogChecker& checker_;
    Timing timing_;
    long n_;
    bool exact_end_;  ///< a row beyond the record is refused (no window: the whole log)
    LogTick tick_;
};

/// The record's timing from its length: duration_s the whole steps T of `rows` ticks,
/// average_from_s 0.75 of it unless written; the envelope checked again.
void timing_from_rows(Scenario& s, long rows, const std::string& path, const std::string& what) {
    const Timing& t = s.timing;
    const double steps =
        std::floor(static_cast<double>(rows) * t.sample_period_s / t.step_period_s + 1e-9);
    if (s.duration_from_log) s.timing.duration_s = steps * t.step_period_s;
    if (s.average_from_log)
        s.timing.average_from_s = std::floor(0.75 * steps + 1e-9) * s.timing.step_period_s;
    const std::vector<Violation> v = validate(s);
    if (v.empty()) return;
    std::string msg = path + ": " + what + " holds " + std::to_string(rows) + " rows (" +
                      num(static_cast<double>(rows) * t.sample_period_s) +
                      " s): timing.duration_s = " + num(s.timing.duration_s) +
                      " s, average_from_s = " + num(s.timing.average_from_s) +
                      " s do not make a record:";
    for (const Violation& x : v) msg += " " + x.key + " = " + x.value + ": " + x.allowed + ";";
    msg.pop_back();
    throw InputError(msg);
}

/// The means a simulation scenario's sensors give: the static model's a_1^c and Ω_1^c plus the
/// harmonic sway's second-order means (sim/sway.hpp: coning, the Earth rate in the tilted axes,
/// the lever arm's centripetal force). The random sway's are zero-mean to first order; its
/// second-order share is bounded: ½ ω_n |θ_rms|² in rate, 2 (ω_n |θ_rms|)² |r| in force.
ExpectedMeans expected_means(const Scenario& s) {
    const StaticTruth t = static_truth(s);
    ExpectedMeans x{t.a_1c, t.omega_1c};
    if (!s.sway.any()) return x;
    x.rate_radps += sway_mean_rate(s.sway, t.omega_1n);
    x.specific_force_mps2 += lever_arm_mean_force(s.sway, t.a_1n, t.omega_1n);
    const double w_n = 2.0 * 3.14159265358979323846 * s.sway.random_frequency_hz;
    const double th2 = s.sway.random_rms_rad.squaredNorm();
    x.rate_allowance_radps = 0.5 * w_n * th2;
    x.specific_force_allowance_mps2 = 2.0 * w_n * w_n * th2 * s.sway.lever_arm_m.norm();
    x.sensors_translate = s.sway.lever_arm_m.norm() > 0.0;
    return x;
}

/// The rows of the record (two passes when the window is chosen from the readings or the
/// record's length is the log's): sets `s`'s timing and rewinds `ticks` to the window.
LogWindow plan_record(LogTicks& ticks, Scenario& s, const LogOptions& opt) {
    LogWindow w = opt.window;
    if (!opt.auto_window && !s.duration_from_log) return w;
    if (ticks.path() == "standard input")
        throw InputError(
            "standard input: --window auto, or a configuration without timing.duration_s, reads "
            "the log twice: give the log as a file");
    LogChecker pre(s.config(), opt.thresholds);
    if (opt.auto_window) pre.find_glitches();
    LogTick t;
    long rows = 0;
    while (ticks.next(t)) {
        pre.add(t.cumulative, t.time_s);
        ++rows;
    }
    const std::string given = w.from_s || w.to_s
                                  ? "the window --from " + (w.from_s ? num(*w.from_s) : "start") +
                                        " --to " + (w.to_s ? num(*w.to_s) : "end")
                                  : std::string("the log");
    if (rows == 0) throw InputError(ticks.path() + ": " + given + " holds no row of the log");
    if (opt.auto_window) {
        if (const auto g = pre.worst_glitch(); g && !opt.force)
            throw InputError(ticks.path() + ": --window auto: " + g->message +
                             "; repair the row, or give the static stretch with --from/--to "
                             "(--force to search anyway)");
        const auto st = pre.longest_static_stretch(kAutoWindowMin_s);
        if (!st) {
            const LogCheckResult c = pre.finish();
            const LogFinding* worst = c.worst_refusal();
            throw InputError(ticks.path() + ": --window auto: " + given + " (" +
                             std::to_string(rows) + " rows) has no stretch of at least " +
                             num(kAutoWindowMin_s) + " s free of refused motion" +
                             (worst != nullptr ? " (worst: " + worst->message + ")" : "") +
                             "; give the static stretch with --from/--to");
        }
        const double t1 =
            s.timing.sample_period_s;  // a tick's middle is half a T1 before its stamp
        w.from_s = st->first_log_time_s - 0.75 * t1;
        w.to_s = st->last_log_time_s - 0.25 * t1;
        rows = st->last_tick - st->first_tick + 1;
    }
    if (s.duration_from_log)
        timing_from_rows(s, rows, ticks.path(), opt.auto_window ? "the auto window" : given);
    ticks.rewind(w);
    return w;
}

LogSpec spec_of(const Scenario& s, LogFormat format) {
    LogSpec spec;
    spec.format = format;
    spec.t1_s = s.timing.sample_period_s;
    spec.pulses = s.pulses;
    spec.axis = s.imu.axis;  // the foreign formats' axes (the native ones are the body's)
    spec.sign = s.imu.sign;
    spec.rates = s.imu.rates;
    return spec;
}

/// A right-handed [imu] axes mapping that puts the IMU axis carrying the mean specific force on
/// body y1: y1 = that signed axis u, x1 = the next axis after it, z1 = x1 × y1 (x-right,
/// y-forward, z-up gives ["x", "z", "-y"]).
std::string mapping_that_works(const ImuAxes& m, const Vec3& f_body) {
    Vec3 f_imu = Vec3::Zero();  // body i = sign[i] × IMU axis axis[i]
    for (int i = 0; i < 3; ++i) f_imu[m.axis[i]] = m.sign[i] * f_body[i];
    int u = 0;
    for (int i = 1; i < 3; ++i)
        if (std::abs(f_imu[i]) > std::abs(f_imu[u])) u = i;
    const int su = f_imu[u] < 0.0 ? -1 : 1;
    const auto name = [](int sign, int axis) {
        return std::string("\"") + (sign < 0 ? "-" : "") + static_cast<char>('x' + axis) + "\"";
    };
    return "[" + name(1, (u + 1) % 3) + ", " + name(su, u) + ", " + name(-su, (u + 2) % 3) + "]";
}

/// The findings' refusals thrown (or, with --force, warnings), the warnings kept. A mounting
/// refusal is never forced (the attitude would contradict the log's own gravity): its message
/// names an [imu] axes mapping that works.
void judge(const std::string& path, const LogCheckResult& c, const Scenario& s, LogFormat format,
           bool force, std::vector<std::string>& warnings) {
    for (const LogFinding& f : c.findings) {
        if (f.severity == Severity::refusal && f.code == "mounting") {
            const bool foreign = format == LogFormat::imu_text || format == LogFormat::psins;
            throw InputError(
                path + ": " + f.message + "; " +
                (foreign
                     ? "[imu] axes = " + mapping_that_works(s.imu, c.mean_specific_force_mps2) +
                           " puts the IMU's up axis on y1 (body x1, y1, z1 as IMU axes)"
                     : std::string("the rows of this format are the body's axes: record them "
                                   "with y1 up, or write the log as imu-text with [imu] axes")) +
                " (--force does not apply: the attitude would contradict the log's gravity)");
        }
        if (f.severity == Severity::refusal) {
            if (!force) throw InputError(path + ": " + f.message + " (--force to align it anyway)");
            warnings.push_back(path + ": " + f.message + "; aligned anyway (--force)");
        } else if (f.severity == Severity::warning) {
            warnings.push_back(path + ": " + f.message);
        }
    }
    if (c.findings_total > static_cast<long>(c.findings.size()))
        warnings.push_back(path + ": " +
                           std::to_string(c.findings_total - static_cast<long>(c.findings.size())) +
                           " more findings of the log checks not shown (the worst " +
                           std::to_string(c.findings.size()) + " are)");
}

}  // namespace

std::optional<ExpectedMeans> scenario_means(const Scenario& s) {
    if (!s.has_truth) return std::nullopt;
    return expected_means(s);
}

/// A psins header's height against the site's: beyond this the gravity differs by 1.5e-4 m/s^2.
constexpr double kHeightTol_m = 50.0;

void check_psins_header(const std::string& path, const PsinsHeader& h, const Scenario& s,
                        bool force, std::vector<std::string>& warnings) {
    const auto mismatch = [&](long line, const std::string& what) {
        const std::string where = path + ":" + std::to_string(line) + ": ";
        if (!force) throw InputError(where + what + " (--force to align it anyway)");
        warnings.push_back(where + what + "; aligned anyway (--force)");
    };
    const auto off = [](double v, double want) {
        return std::abs(v - want) > kMetaTol * std::max(1.0, std::abs(want));
    };
    if (off(1e-3 * h.interval_ms, s.timing.sample_period_s))
        mismatch(h.lines[1], "interval_ms = " + num(h.interval_ms) +
                                 ": the scenario's timing.t1_s gives " +
                                 num(1e3 * s.timing.sample_period_s) +
                                 " ms; expected a log of this scenario's sensors");
    const Site site = s.site();
    const double geodetic = units::rad_to_deg(s.latitude_rad + site.mu_rad);
    if (off(h.latitude_deg, geodetic))
        mismatch(h.lines[1], "latitude_deg = " + num(h.latitude_deg) +
                                 " (geodetic): the scenario's site gives " +
                                 degrees(units::deg_to_rad(geodetic)) +
                                 " deg geodetic; expected a log recorded at this site");
    if (s.geodetic_site ? std::abs(h.height_m - s.height_m) > kHeightTol_m
                        : std::abs(h.height_m) > kHeightTol_m)
        mismatch(h.lines[1],
                 "height_m = " + num(h.height_m) +
                     (s.geodetic_site
                          ? ": the scenario's site.height_m is " + num(s.height_m) +
                                " m; expected a log recorded at this site"
                          : std::string(": the scenario's site is at sea level (latitude_deg, "
                                        "gravity (1)): its gravity is off by the free-air term; "
                                        "give site.geodetic_latitude_deg and site.height_m")));
    static const char* const kScale[6] = {"gyro_x_scale_arcsec", "gyro_y_scale_arcsec",
                                          "gyro_z_scale_arcsec", "accel_x_scale_ugs",
                                          "accel_y_scale_ugs",   "accel_z_scale_ugs"};
    for (std::size_t i = 0; i < 6; ++i) {
        const bool gyro = i < 3;
        const double want = gyro ? s.pulses.gyro_rad : s.pulses.accel_mps;
        if (off(h.weights[i], want) && std::abs(h.weights[i] - want) > kMetaTol * std::abs(want))
            mismatch(h.lines[2],
                     std::string(kScale[i]) + " = " + num(h.scales[i]) + " (" + num(h.weights[i]) +
                         (gyro ? " rad" : " m/s with g = " + num(h.g_mps2)) + "): the scenario's " +
                         (gyro ? "gyro.quantum_arcsec" : "accel.quantum_mps") + " gives " +
                         num(want) + (gyro ? " rad" : " m/s") +
                         "; expected a log of this scenario's sensors");
    }
}

AlignmentRun align_from_log(const Scenario& scenario, const std::string& path,
                            const LogOptions& opt, const RunOptions& o, LogReport* report) {
    LogReport local;
    LogReport& rep = report != nullptr ? *report : local;
    rep = LogReport{};
    Scenario s = scenario;  // its timing may come from the log's window
    LogSpec spec = spec_of(s, opt.format);
    spec.window = opt.window;
    LogTicks ticks(path, spec);
    rep.format = ticks.format();
    rep.metadata = ticks.metadata();
    if (const PsinsHeader* h = ticks.psins())
        check_psins_header(ticks.path(), *h, s, opt.force, rep.warnings);
    const bool given = opt.window.from_s.has_value() || opt.window.to_s.has_value();
    plan_record(ticks, s, opt);
    // a record that is a window of the log (or the log's length) has no fixed number of ticks
    std::vector<LogMeta> meta = ticks.metadata();
    if (given || opt.auto_window || s.duration_from_log)
        meta.erase(std::remove_if(meta.begin(), meta.end(),
                                  [](const LogMeta& m) { return m.key == "ticks"; }),
                   meta.end());
    check_log_metadata(ticks.path(), meta, ticks.format(), s, opt.force, rep.warnings);
    rep.timing = s.timing;
    rep.window.chosen = opt.auto_window ? "auto" : given ? "given" : "whole";
    AlignmentRun run;
    if (s.has_truth) run = static_run(s);
    // a simulation scenario says what the sensors read on average: a log that is not of its
    // sensors and attitude (an axis swapped, negated or scaled) is refused against it ("scenario")
    LogChecker checker(s.config(), opt.thresholds, scenario_means(s));
    Aligner aligner(s.config(), o.method);
    if (o.keep_history) aligner.keep_history();
    if (o.measure_noise) aligner.measure_noise();
    // the whole log must end with the record, unless its length made the record (then the rows
    // after the last whole step T are left out, and log_window says which were used)
    LogRecordSource source(ticks, checker, s.timing,
                           !given && !opt.auto_window && !s.duration_from_log);
    run_pipeline(aligner, source, -1);
    rep.first_time_s = ticks.first_time_s();
    rep.last_time_s = ticks.last_time_s();
    rep.window.from_s = source.last().index > 0 ? ticks.first_time_s() : 0.0;
    rep.window.to_s = source.last().time_s;
    rep.window.rows = source.last().index;
    rep.checks = checker.finish();
    judge(ticks.path(), rep.checks, s, ticks.format(), opt.force, rep.warnings);
    run.filter = aligner.result();
    run.history = aligner.take_history();
    if (!s.has_truth)  // the analytic solution (14)-(27) of the log's own means
        run.analytic = analytic_alignment(s.site(), rep.checks.mean_specific_force_mps2,
                                          rep.checks.mean_rate_radps);
    return run;
}

AlignmentRun align_from_log(const Scenario& s, const std::string& path, LogFormat format,
                            const RunOptions& o) {
    LogOptions opt;
    opt.format = format;
    return align_from_log(s, path, opt, o, nullptr);
}

}  // namespace sinsalign::io
