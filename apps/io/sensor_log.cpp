#include "io/sensor_log.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "io/imu_text.hpp"
#include "io/output.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::io {

namespace {

constexpr int kFields = 7;
constexpr std::size_t kReadBuffer = std::size_t{1} << 20;  // 1 MiB
/// The longest line read: a row is under 200 bytes, a comment line names a path (PATH_MAX).
constexpr std::size_t kMaxLine = std::size_t{16} << 10;  // 16 KiB
/// The most lines before the header (comments, metadata): the writer puts 7.
constexpr long kMaxHeaderLines = 1000;
constexpr std::size_t kWriteBuffer = std::size_t{1} << 18;  // 256 KiB
constexpr std::size_t kMaxRow = 7 * 32;                     // 7 fields of at most 25 chars + ','
/// Time of the n-th row: n·T1 within this fraction of T1.
constexpr double kTimeTol = 1e-6;
/// Metadata lines must give the scenario's weights and T1 to this relative tolerance.
constexpr double kMetaTol = 1e-9;

constexpr const char* kCountsHeader =
    "t_s,gyro_x_pulses,gyro_y_pulses,gyro_z_pulses,accel_x_pulses,accel_y_pulses,accel_z_pulses";
constexpr const char* kIncrementsHeader =
    "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps";
constexpr const char* kCountsNames[kFields] = {"t_s",           "gyro_x_pulses",  "gyro_y_pulses",
                                               "gyro_z_pulses", "accel_x_pulses", "accel_y_pulses",
                                               "accel_z_pulses"};
constexpr const char* kIncrementsNames[kFields] = {
    "t_s", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad", "dv_x_mps", "dv_y_mps", "dv_z_mps"};
constexpr const char* kIncrementsUnits[kFields] = {"s", "rad", "rad", "rad", "m/s", "m/s", "m/s"};

/// Shortest text that reads back as the same double.
std::string num(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

/// An angle of the scenario in degrees to 15 digits: 30, not 29.999999999999996 (the metadata
/// check allows 1e-9 relative).
std::string degrees(double rad) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.15g", units::rad_to_deg(rad));
    return buf;
}

/// The time of tick n, n·T1, as the closest double to the decimal number when T1 is 1/R for a
/// whole R (103/1000 prints as 0.103, where 103 × 0.001 would print as 0.10300000000000001).
double tick_time(long n, double t1_s) {
    const double r = std::round(1.0 / t1_s);
    if (r >= 1.0 && std::abs(r * t1_s - 1.0) < 1e-12) return static_cast<double>(n) / r;
    return static_cast<double>(n) * t1_s;
}

bool is_space(char c) { return c == ' ' || c == '\t'; }

void trim(const char*& b, const char*& e) {
    while (b < e && is_space(*b)) ++b;
    while (e > b && is_space(e[-1])) --e;
}

/// A field as it is quoted in a message: trimmed, at most 40 characters, control bytes as '?'.
std::string shown(const char* b, const char* e) {
    trim(b, e);
    const bool cut = e - b > 40;
    std::string s(b, cut ? b + 40 : e);
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    return "'" + s + (cut ? "...'" : "'");
}

std::string without_spaces(const char* b, const char* e) {
    std::string s;
    s.reserve(static_cast<std::size_t>(e - b));
    for (const char* p = b; p < e; ++p)
        if (!is_space(*p)) s += *p;
    return s;
}

bool parse_double(const std::string& text, double& v) {
    const char* b = text.data();
    const char* e = b + text.size();
    trim(b, e);
    if (b < e && *b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    return r.ec == std::errc() && r.ptr == e && b < e && std::isfinite(v);
}

}  // namespace

// --- formats ----------------------------------------------------------------------------------

LogFormat parse_log_format(const std::string& name) {
    if (name == "counts") return LogFormat::counts;
    if (name == "increments") return LogFormat::increments;
    if (name == "auto") return LogFormat::automatic;
    if (name == "imu-text") return LogFormat::imu_text;
    throw InputError("log format '" + name + "': expected counts, increments, imu-text or auto");
}

const char* log_format_name(LogFormat f) {
    switch (f) {
        case LogFormat::counts:
            return "counts";
        case LogFormat::increments:
            return "increments";
        case LogFormat::imu_text:
            return "imu-text";
        case LogFormat::automatic:
            break;
    }
    return "auto";
}

const char* log_header(LogFormat f) {
    switch (f) {
        case LogFormat::counts:
            return kCountsHeader;
        case LogFormat::increments:
            return kIncrementsHeader;
        case LogFormat::imu_text:
        case LogFormat::automatic:
            break;
    }
    return "";
}

// --- writer -----------------------------------------------------------------------------------

LogWriter::LogWriter(std::ostream& os, LogFormat format, const Scenario& s,
                     const std::string& scenario_name)
    : os_(os), format_(format), t1_s_(s.timing.t1_s), buf_(kWriteBuffer) {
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
        << "# t1_s = " << num(s.timing.t1_s) << '\n'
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

// --- reader -----------------------------------------------------------------------------------

LogReader::LogReader(const std::string& path, LogFormat format, double t1_s)
    : path_(path == "-" ? "standard input" : path), t1_s_(t1_s), buf_(kReadBuffer) {
    if (path == "-") {
        file_ = stdin;
    } else {
        file_ = std::fopen(path.c_str(), "rb");
        if (file_ == nullptr)
            fail(0, std::string("cannot open file (") + std::strerror(errno) + ")");
    }
    try {
        read_header(format);
    } catch (...) {  // the destructor does not run for a constructor that throws
        if (file_ != stdin) std::fclose(file_);
        file_ = nullptr;
        throw;
    }
}

LogReader::~LogReader() {
    if (file_ != nullptr && file_ != stdin) std::fclose(file_);
}

void LogReader::fail(long line, const std::string& what) const {
    throw InputError(line > 0 ? path_ + ":" + std::to_string(line) + ": " + what
                              : path_ + ": " + what);
}

bool LogReader::read_line(const char*& begin, const char*& end) {
    for (;;) {
        char* base = buf_.data();
        if (pos_ < end_) {
            const std::size_t span = std::min(end_ - pos_, kMaxLine + 2);  // + "\r\n"
            const void* nl = std::memchr(base + pos_, '\n', span);
            if (nl == nullptr && span == kMaxLine + 2) too_long();
            if (nl != nullptr) {
                begin = base + pos_;
                end = static_cast<const char*>(nl);
                pos_ = static_cast<std::size_t>(end - base) + 1;
                ++line_;
                if (end > begin && end[-1] == '\r') --end;
                return true;
            }
        }
        if (eof_) {
            if (pos_ < end_)
                fail(line_ + 1,
                     "the last line has no newline: the log is cut short; expected every line to "
                     "end with a newline");
            return false;
        }
        if (pos_ > 0) {  // keep the partial line, refill behind it
            std::memmove(base, base + pos_, end_ - pos_);
            end_ -= pos_;
            pos_ = 0;
        }
        if (end_ == buf_.size()) too_long();  // not reached: kMaxLine < kReadBuffer
        const std::size_t got = std::fread(base + end_, 1, buf_.size() - end_, file_);
        if (got == 0) {
            if (std::ferror(file_))
                fail(0, std::string("read error (") + std::strerror(errno) + ")");
            eof_ = true;
        }
        end_ += got;
    }
}

void LogReader::too_long() const {
    fail(line_ + 1, "line longer than " + std::to_string(kMaxLine >> 10) +
                        " KiB: expected rows of 7 comma-separated numbers");
}

void LogReader::read_header(LogFormat requested) {
    const char* b = nullptr;
    const char* e = nullptr;
    const std::string expected = std::string("expected the header '") + kCountsHeader +
                                 "' (counts) or '" + kIncrementsHeader + "' (increments)";
    for (;;) {
        if (!read_line(b, e)) fail(line_ + 1, "no header: " + expected);
        if (line_ > kMaxHeaderLines)
            fail(line_, "no header in the first " + std::to_string(kMaxHeaderLines) +
                            " lines: " + expected);
        if (line_ == 1 && e - b >= 3 && std::memcmp(b, "\xEF\xBB\xBF", 3) == 0) b += 3;  // BOM
        if (b == e || *b != '#') break;
        // "# key = value" lines are metadata; any other comment is free text
        const char* p = b + 1;
        const char* q = e;
        trim(p, q);
        const char* k = p;
        while (p < q && (std::isalnum(static_cast<unsigned char>(*p)) || *p == '_' || *p == '.'))
            ++p;
        const char* ke = p;
        while (p < q && is_space(*p)) ++p;
        if (ke > k && p < q && *p == '=') {
            const char* v = p + 1;
            trim(v, q);
            meta_.push_back({std::string(k, ke), std::string(v, q), line_});
        }
    }
    const std::string h = without_spaces(b, e);
    LogFormat found = LogFormat::automatic;
    if (h == kCountsHeader) found = LogFormat::counts;
    if (h == kIncrementsHeader) found = LogFormat::increments;
    if (found == LogFormat::automatic)
        fail(line_, "header " + shown(b, e) + ": " + expected +
                        " (rows without a header: --data-format imu-text)");
    if (requested != LogFormat::automatic && requested != found)
        fail(line_, std::string("this is the header of the ") + log_format_name(found) +
                        " format: expected the " + log_format_name(requested) + " header '" +
                        log_header(requested) +
                        "' (format requested: " + log_format_name(requested) + ")");
    format_ = found;
}

bool LogReader::next() {
    const char* b = nullptr;
    const char* e = nullptr;
    if (!read_line(b, e)) return false;
    ++n_;
    parse_row(b, e);
    check_time();
    return true;
}

void LogReader::parse_row(const char* b, const char* e) {
    const char* const* names = format_ == LogFormat::counts ? kCountsNames : kIncrementsNames;
    const auto wrong_count = [&](int fields) {
        fail(line_, std::to_string(fields) + (fields == 1 ? " field" : " fields") +
                        ", expected 7: " + log_header(format_));
    };
    if (b == e)
        fail(line_, std::string("empty line: expected a row of 7 fields ") + log_header(format_));
    const char* p = b;
    for (int i = 0; i < kFields; ++i) {
        const char* fe =
            static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(e - p)));
        if (i < kFields - 1) {
            if (fe == nullptr) wrong_count(i + 1);
        } else {
            if (fe != nullptr) wrong_count(kFields + static_cast<int>(std::count(fe, e, ',')));
            fe = e;
        }
        const char* fb = p;
        const char* fend = fe;
        trim(fb, fend);
        if (fb < fend && *fb == '+' && fend - fb > 1 && fb[1] != '-') ++fb;
        if (i == 0 || format_ == LogFormat::increments) {
            double v = 0.0;
            const auto r = std::from_chars(fb, fend, v);
            const char* unit = kIncrementsUnits[i];
            if (r.ec == std::errc::result_out_of_range)
                fail(line_, std::string(names[i]) + " = " + shown(p, fe) +
                                ": out of the range of a double; expected a finite number (" +
                                unit + ")");
            if (r.ec != std::errc() || r.ptr != fend || fb == fend)
                fail(line_, std::string(names[i]) + " = " + shown(p, fe) + ": expected a number (" +
                                unit + ")");
            if (!std::isfinite(v))
                fail(line_, std::string(names[i]) + " = " + shown(p, fe) +
                                ": expected a finite number (" + unit + ")");
            if (i == 0)
                t_s_next_ = v;
            else
                inc_[i - 1] = v;
        } else {
            std::int64_t v = 0;
            const auto r = std::from_chars(fb, fend, v);
            if (r.ec == std::errc::result_out_of_range)
                fail(line_, std::string(names[i]) + " = " + shown(p, fe) +
                                ": out of the range of a 64-bit count; expected an integer "
                                "(cumulative pulses)");
            if (r.ec != std::errc() || r.ptr != fend || fb == fend)
                fail(line_, std::string(names[i]) + " = " + shown(p, fe) +
                                ": expected an integer (cumulative pulses)");
            counts_[static_cast<std::size_t>(i - 1)] = v;
        }
        p = fe + 1;
    }
}

void LogReader::check_time() {
    const double t = t_s_next_;
    const double expect = static_cast<double>(n_) * t1_s_;
    const double tol = kTimeTol * t1_s_;
    if (std::abs(t - expect) <= tol) {
        t_s_ = t;
        return;
    }
    const std::string n = std::to_string(n_);
    const std::string want = "expected t_s = " + num(tick_time(n_, t1_s_)) + " = " + n + " * t1_s";
    const std::string where = " (row " + n + ", t1_s = " + num(t1_s_) + " s)";
    if (n_ > 1 && t <= t_s_)
        fail(line_, "t_s = " + num(t) + " does not increase (previous row t_s = " + num(t_s_) +
                        "): " + want + where);
    const double m = std::round(t / t1_s_);
    if (m > static_cast<double>(n_) && std::abs(t - m * t1_s_) <= tol) {
        const double missing = m - static_cast<double>(n_);
        fail(line_, "gap: t_s = " + num(t) + " is tick " + num(m) + ", " + num(missing) +
                        (missing == 1.0 ? " tick" : " ticks") +
                        " of T1 missing before it: " + want + where);
    }
    fail(line_, "t_s = " + num(t) + ": " + want + " to within 1e-6 * t1_s" + where);
}

// --- increments -> cumulative readings ----------------------------------------------------------

void IncrementSum::add(const Array6& increment) noexcept {
    for (int i = 0; i < 6; ++i) {
        const double x = increment[i];
        const double s = sum_[i];
        const double t = s + x;
        if (std::abs(s) >= std::abs(x))
            comp_[i] += (s - t) + x;
        else
            comp_[i] += (x - t) + s;
        sum_[i] = t;
        value_[i] = t + comp_[i];
    }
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

void check_log_metadata(const std::string& path, const std::vector<LogMeta>& meta, LogFormat format,
                        const Scenario& s, bool force, std::vector<std::string>& warnings) {
    const auto deg = [](double rad) {  // the scenario's value as the file wrote it
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.12g", units::rad_to_deg(rad));
        return std::string(buf);
    };
    const auto where = [&](long line) {
        return line > 0 ? path + ":" + std::to_string(line) + ": " : path + ": ";
    };
    const auto mismatch = [&](const LogMeta& m, const std::string& what) {
        if (!force) throw InputError(where(m.line) + what + " (--force to align it anyway)");
        warnings.push_back(where(m.line) + what + "; aligned anyway (--force)");
    };
    const auto value_of = [&](const LogMeta& m, const char* unit) {
        double v = 0.0;
        if (!parse_double(m.value, v))
            throw InputError(where(m.line) + m.key + " = '" + m.value +
                             "': expected a finite number (" + unit + ")");
        return v;
    };
    const auto check = [&](const LogMeta& m, double want, const std::string& source,
                           const char* unit, const char* of) {
        const double v = value_of(m, unit);
        if (std::abs(v - want) > kMetaTol * std::abs(want))
            mismatch(m, m.key + " = " + m.value + ": the scenario's " + source + " gives " +
                            num(want) + " " + unit + "; expected a log of this scenario's " + of);
    };
    for (const LogMeta& m : meta) {
        if (m.key == "t1_s") {
            check(m, s.timing.t1_s, "timing.t1_s", "s", "sensors");
        } else if (m.key == "gyro_pulse_rad") {
            check(m, s.pulses.gyro_rad, "gyro.quantum_arcsec", "rad", "sensors");
        } else if (m.key == "accel_pulse_mps") {
            check(m, s.pulses.accel_mps, "accel.quantum_mps", "m/s", "sensors");
        } else if (m.key == "latitude_deg") {
            const double v = value_of(m, "deg");
            const double want = units::rad_to_deg(s.latitude_rad);
            if (std::abs(v - want) > kMetaTol * std::max(1.0, std::abs(want)))
                mismatch(m, "latitude_deg = " + m.value + ": the scenario's site.latitude_deg = " +
                                deg(s.latitude_rad) + " deg; expected a log recorded at this site");
        } else if (m.key == "azimuth_deg") {
            const double v = value_of(m, "deg");
            const double want = units::rad_to_deg(s.azimuth_rad);
            const double d = std::remainder(v - want, 360.0);
            if (std::abs(d) > kMetaTol * std::max(1.0, std::abs(want)))
                mismatch(m, "azimuth_deg = " + m.value + ": the scenario's site.azimuth_deg = " +
                                deg(s.azimuth_rad) + " deg; expected a log recorded at this site");
        } else if (m.key == "ticks") {
            const long want = s.timing.ticks_t1();
            if (m.value != std::to_string(want))
                throw InputError(where(m.line) + "ticks = " + m.value + ": expected " +
                                 std::to_string(want) +
                                 " (timing.duration_s = " + num(s.timing.duration_s) +
                                 " s of t1_s = " + num(s.timing.t1_s) + " s)");
        } else if (m.key == "format") {
            if (m.value != log_format_name(format))
                throw InputError(where(m.line) + "format = " + m.value + ": the rows are in the " +
                                 log_format_name(format) + " format; expected " +
                                 log_format_name(format));
        }
    }
}

LogSource::LogSource(LogReader& reader, const AlignmentConfig& c)
    : r_(reader),
      t1_s_(c.timing.t1_s),
      duration_s_(c.timing.duration_s),
      ticks_(c.timing.ticks_t1()) {
    for (int i = 0; i < 3; ++i) {
        weights_[i] = c.pulses.gyro_rad;
        weights_[3 + i] = c.pulses.accel_mps;
    }
}

bool LogSource::next(Array6& cumulative) {
    if (r_.tick() >= ticks_) {
        if (r_.next())
            r_.fail(r_.line(),
                    "row " + std::to_string(r_.tick()) + " (t_s = " + num(r_.t_s()) +
                        ") is beyond the scenario's end: expected " + std::to_string(ticks_) +
                        " rows, up to t_s = timing.duration_s = " + num(duration_s_) + " s");
        return false;
    }
    if (!r_.next())
        r_.fail(r_.line() + 1,
                "the log ends after " + std::to_string(r_.tick()) + " rows (t_s = " +
                    num(tick_time(r_.tick(), t1_s_)) + "): expected " + std::to_string(ticks_) +
                    " rows, up to t_s = timing.duration_s = " + num(duration_s_) + " s");
    if (r_.format() == LogFormat::counts) {
        const PulseCounts& c = r_.counts();
        for (int i = 0; i < 6; ++i)
            cumulative[i] = static_cast<double>(c[static_cast<std::size_t>(i)]) * weights_[i];
    } else {
        sum_.add(r_.increments());
        cumulative = sum_.value();
    }
    return true;
}

AlignmentRun align_from_log(const Scenario& s, const std::string& path, const LogOptions& opt,
                            const RunOptions& o, LogReport* report) {
    LogReport local;
    LogReport& rep = report != nullptr ? *report : local;
    rep = LogReport{};
    AlignmentRun run;
    if (s.has_truth) run = static_run(s);
    LogChecker checker(s.config(), opt.thresholds);
    Aligner aligner(s.config(), o.method);
    if (o.keep_history) aligner.keep_history();
    if (opt.format == LogFormat::imu_text) {
        ImuTextReader r(path, s.imu, s.timing.t1_s);
        rep.format = LogFormat::imu_text;
        rep.metadata = r.metadata();
        check_log_metadata(r.path(), r.metadata(), LogFormat::imu_text, s, opt.force, rep.warnings);
        ImuTextSource source(r, s.config());
        CheckedSource checked(source, checker, [&r] { return r.t_s(); });
        run_pipeline(aligner, checked, -1);
        rep.first_time_s = r.first_t_s();
        rep.last_time_s = r.t_s();
    } else {
        LogReader r(path, opt.format, s.timing.t1_s);
        rep.format = r.format();
        rep.metadata = r.metadata();
        check_log_metadata(r.path(), r.metadata(), r.format(), s, opt.force, rep.warnings);
        LogSource source(r, s.config());
        CheckedSource checked(source, checker, [&r] { return r.t_s(); });
        run_pipeline(aligner, checked, -1);
        rep.first_time_s = s.timing.t1_s;
        rep.last_time_s = r.t_s();
    }
    const std::string shown_path = path == "-" ? "standard input" : path;
    rep.checks = checker.finish();
    for (const LogFinding& f : rep.checks.findings) {
        if (f.severity == Severity::refusal) {
            if (!opt.force)
                throw InputError(shown_path + ": " + f.message + " (--force to align it anyway)");
            rep.warnings.push_back(shown_path + ": " + f.message + "; aligned anyway (--force)");
        } else if (f.severity == Severity::warning) {
            rep.warnings.push_back(shown_path + ": " + f.message);
        }
    }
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
