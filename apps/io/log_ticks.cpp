#include "io/log_ticks.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "io/errors.hpp"
#include "sinsalign/core/numerics.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::io {

namespace {

constexpr int kNative = 7;
/// Time of the n-th native row: n·T1 within this fraction of T1.
constexpr double kTimeTol = 1e-6;
/// The most lines before the header of a native log (comments, metadata): the writer puts 9.
constexpr long kMaxHeadLines = 1000;
constexpr const char* kCountsHeader =
    "t_s,gyro_x_pulses,gyro_y_pulses,gyro_z_pulses,accel_x_pulses,accel_y_pulses,accel_z_pulses";
constexpr const char* kIncrementsHeader =
    "t_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,dv_x_mps,dv_y_mps,dv_z_mps";
constexpr const char* kCountsNames[kNative] = {"t_s",           "gyro_x_pulses",  "gyro_y_pulses",
                                               "gyro_z_pulses", "accel_x_pulses", "accel_y_pulses",
                                               "accel_z_pulses"};
constexpr const char* kIncrementsNames[kNative] = {
    "t_s", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad", "dv_x_mps", "dv_y_mps", "dv_z_mps"};
constexpr const char* kIncrementsUnits[kNative] = {"s", "rad", "rad", "rad", "m/s", "m/s", "m/s"};
constexpr const char* kTextNames[kNative] = {"time", "dtheta_x", "dtheta_y", "dtheta_z",
                                             "dv_x", "dv_y",     "dv_z"};
constexpr const char* kPsinsNames[7] = {"gx", "gy", "gz", "ax", "ay", "az", "dt_us"};
constexpr const char* kExpectedHeader =
    "expected the header 't_s,gyro_x_pulses,gyro_y_pulses,gyro_z_pulses,accel_x_pulses,"
    "accel_y_pulses,accel_z_pulses' (counts) or 't_s,dtheta_x_rad,dtheta_y_rad,dtheta_z_rad,"
    "dv_x_mps,dv_y_mps,dv_z_mps' (increments)";

std::string num(double v) { return shortest(v); }

std::string without_blanks(const char* b, const char* e) {
    std::string s;
    for (const char* p = b; p < e; ++p)
        if (*p != ' ' && *p != '\t') s += *p;
    return s;
}

/// "name = 'x': expected ..." for a field that is not a number of the kind wanted: `want`
/// names the kind ("an integer (cumulative pulses)"), `unit` the unit of a finite number.
std::string number_problem(NumberError err, const std::string& name, const Field& f,
                           const std::string& want, const std::string& unit) {
    const std::string shown = name + " = " + quoted(f.b, f.e);
    if (err == NumberError::range && unit.empty()) return shown + ": out of the range of " + want;
    if (err == NumberError::range)
        return shown + ": out of the range of a double; expected a finite number (" + unit + ")";
    if (err == NumberError::not_finite) return shown + ": expected a finite number (" + unit + ")";
    return shown + ": expected " + want;
}

/// The message of an imu-text time stamp that check_text_time() refused (the first of its three
/// tests that fails): built only then, so that a good row allocates nothing.
[[noreturn, gnu::cold]] void text_time_problem(const LogTicks& r, double t, double prev_s,
                                               double t1) {
    const double step = t - prev_s;
    const std::string prev = " (previous row time = " + num(prev_s) + "; t1_s = " + num(t1) + " s)";
    if (!(step > 0.0))
        r.fail(r.line(), "time = " + num(t) + " does not increase" + prev +
                             ": expected steps of t1_s within 1 %");
    if (step > LogTicks::kGap * t1) {
        const double missing = std::round(step / t1) - 1.0;
        r.fail(r.line(), "gap: time = " + num(t) + " is " + num(step) +
                             " s after the previous row, about " + num(missing) +
                             (missing == 1.0 ? " row" : " rows") + " missing" + prev +
                             ": expected steps of t1_s within 1 %, a step > 1.5 t1_s is a gap");
    }
    r.fail(r.line(), "time = " + num(t) + ": a step of " + num(step) + " s" + prev +
                         ": expected steps of t1_s within 1 % (jitter); another rate needs another "
                         "timing.t1_s");
}

}  // namespace

double tick_time(long n, double t1_s) {
    const double r = std::round(1.0 / t1_s);
    if (r >= 1.0 && std::abs(r * t1_s - 1.0) < 1e-12) return static_cast<double>(n) / r;
    return static_cast<double>(n) * t1_s;
}

// --- formats ----------------------------------------------------------------------------------

LogFormat parse_log_format(const std::string& name) {
    if (name == "counts") return LogFormat::counts;
    if (name == "increments") return LogFormat::increments;
    if (name == "auto") return LogFormat::automatic;
    if (name == "imu-text") return LogFormat::imu_text;
    if (name == "psins") return LogFormat::psins;
    throw InputError("log format '" + name +
                     "': expected counts, increments, imu-text, psins or auto");
}

const char* log_format_name(LogFormat f) {
    switch (f) {
        case LogFormat::counts:
            return "counts";
        case LogFormat::increments:
            return "increments";
        case LogFormat::imu_text:
            return "imu-text";
        case LogFormat::psins:
            return "psins";
        case LogFormat::automatic:
            break;
    }
    return "auto";
}

const char* log_header(LogFormat f) {
    if (f == LogFormat::counts) return kCountsHeader;
    if (f == LogFormat::increments) return kIncrementsHeader;
    return "";
}

// --- increments -> cumulative readings --------------------------------------------------------

// --- the head: comments, metadata, the header line or the three psins rows
// ------------------------

LogTicks::LogTicks(const std::string& path, const LogSpec& spec) : lines_(path), spec_(spec) {
    format_ = spec.format;
    set_window(spec.window);
    read_head();
}

void LogTicks::set_window(const LogWindow& w) {
    spec_.window = w;
    from_ = w.from_s.value_or(-std::numeric_limits<double>::infinity());
    to_ = w.to_s.value_or(std::numeric_limits<double>::infinity());
}

void LogTicks::read_head() {
    if (format_ == LogFormat::psins) return read_psins_head();
    if (format_ != LogFormat::imu_text) return read_native_head();
    // imu-text: "# key = value" before the first row is metadata; the rows follow
    const char* b = nullptr;
    const char* e = nullptr;
    while (lines_.next(b, e)) {
        trim_blanks(b, e);
        if (b < e && *b == '#') {
            if (lines_.line() > kMaxHeadLines)
                fail(lines_.line(), "more than " + std::to_string(kMaxHeadLines) +
                                        " comment lines before the first row: expected rows "
                                        "'time dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z'");
            read_metadata(b, e, lines_.line(), meta_);
            continue;
        }
        lines_.unread();
        return;
    }
}

void LogTicks::read_native_head() {
    const char* b = nullptr;
    const char* e = nullptr;
    for (;;) {
        if (!lines_.next(b, e))
            fail(lines_.line() + 1, std::string("no header: ") + kExpectedHeader);
        if (lines_.line() > kMaxHeadLines)
            fail(lines_.line(), "no header in the first " + std::to_string(kMaxHeadLines) +
                                    " lines: " + kExpectedHeader);
        if (lines_.line() == 1 && format_ == LogFormat::automatic && e > b && *b == '%' &&
            std::string(b, e).find("PSINS") != std::string::npos) {
            format_ = LogFormat::psins;  // the toolbox's first line
            lines_.unread();
            return read_psins_head();
        }
        if (b == e || *b != '#') break;
        read_metadata(b, e, lines_.line(), meta_);
    }
    const std::string h = without_blanks(b, e);
    LogFormat found = LogFormat::automatic;
    if (h == kCountsHeader) found = LogFormat::counts;
    if (h == kIncrementsHeader) found = LogFormat::increments;
    if (found == LogFormat::automatic)
        fail(lines_.line(), "header " + quoted(b, e) + ": " + kExpectedHeader +
                                " (rows without a header: --data-format imu-text or psins)");
    if (format_ != LogFormat::automatic && format_ != found)
        fail(lines_.line(), std::string("this is the header of the ") + log_format_name(found) +
                                " format: expected the " + log_format_name(format_) + " header '" +
                                log_header(format_) +
                                "' (format requested: " + log_format_name(format_) + ")");
    format_ = found;
    if (format_ == LogFormat::counts)
        for (int i = 0; i < 6; ++i)
            weights_[i] = i < 3 ? spec_.pulses.gyro_rad : spec_.pulses.accel_mps;
}

void LogTicks::read_psins_head() {
    const char* b = nullptr;
    const char* e = nullptr;
    int k = 0;
    while (k < 3) {
        if (!lines_.next(b, e))
            fail(lines_.line() + 1,
                 "the log ends before its 3 header rows: expected [pitch roll yaw (deg) vE vN vU "
                 "(m/s)], [latitude longitude (deg) height (m) t0 (s) interval (ms) g (m/s^2)], "
                 "[6 scale factors: gyro arcsec, accelerometer ug*s]");
        if (const void* c = std::memchr(b, '%', static_cast<std::size_t>(e - b)))
            e = static_cast<const char*>(c);
        trim_blanks(b, e);
        if (b < e) read_psins_row(b, e, k++);
    }
    const double arcsec = units::kRadPerArcsec;
    for (int i = 0; i < 6; ++i)
        psins_.weights[static_cast<std::size_t>(i)] =
            psins_.scales[static_cast<std::size_t>(i)] * (i < 3 ? arcsec : 1e-6 * psins_.g_mps2);
    for (int i = 0; i < 6; ++i) weights_[i] = psins_.weights[static_cast<std::size_t>(i)];
}

void LogTicks::read_psins_row(const char* b, const char* e, int k) {
    static const char* const kRows[3][6] = {
        {"pitch0_deg", "roll0_deg", "yaw0_deg", "vE0_mps", "vN0_mps", "vU0_mps"},
        {"latitude_deg", "longitude_deg", "height_m", "t0_s", "interval_ms", "g_mps2"},
        {"gyro_x_scale_arcsec", "gyro_y_scale_arcsec", "gyro_z_scale_arcsec", "accel_x_scale_ugs",
         "accel_y_scale_ugs", "accel_z_scale_ugs"}};
    Field f[8];
    const int n = split_fields(b, e, Separators::blank, f, 8);
    if (k == 0) columns_ = n;
    if ((n != 6 && n != 7) || n != columns_)
        fail(lines_.line(), "header row " + std::to_string(k + 1) + ": " + std::to_string(n) +
                                " numbers, expected " + std::to_string(k == 0 ? 6 : columns_) +
                                " (6, or 7 with a time dither column)");
    double v[7] = {};
    for (int i = 0; i < n; ++i)
        if (const NumberError err = parse_real(f[i].b, f[i].e, v[i]); err != NumberError::none)
            fail(lines_.line(), number_problem(err, i < 6 ? kRows[k][i] : "dither_column", f[i],
                                               "a finite number", "the toolbox's units"));
    psins_.lines[static_cast<std::size_t>(k)] = lines_.line();
    psins_.dither = columns_ == 7;
    if (k == 0) std::copy(v, v + 6, psins_.attitude_velocity.begin());
    if (k == 2) std::copy(v, v + 6, psins_.scales.begin());
    if (k != 1) return;
    psins_.latitude_deg = v[0];
    psins_.longitude_deg = v[1];
    psins_.height_m = v[2];
    psins_.t0_s = v[3];
    psins_.interval_ms = v[4];
    psins_.g_mps2 = v[5];
    if (!(v[4] > 0.0))
        fail(lines_.line(), "interval_ms = " + quoted(f[4].b, f[4].e) +
                                ": expected the sampling interval in ms, > 0");
    if (!(v[5] > 0.0 && v[5] < 100.0))
        fail(lines_.line(), "g_mps2 = " + quoted(f[5].b, f[5].e) +
                                ": expected the g of the ug unit, in (0, 100) m/s^2");
}

// --- rows ---------------------------------------------------------------------------------------

bool LogTicks::data_line(const char*& b, const char*& e) {
    if (format_ == LogFormat::counts || format_ == LogFormat::increments) {
        if (!lines_.next(b, e)) return false;
        if (b == e) empty_line();
        return true;
    }
    const char comment = format_ == LogFormat::psins ? '%' : '#';
    while (lines_.next(b, e)) {  // blank lines and comments are skipped, a comment may end a row
        if (const void* c = std::memchr(b, comment, static_cast<std::size_t>(e - b)))
            e = static_cast<const char*>(c);
        trim_blanks(b, e);
        if (b == e) continue;
        if (format_ == LogFormat::imu_text && row_ == 0 && !header_seen_) {
            Field f[1];
            split_fields(b, e, Separators::blank_or_comma, f, 1);
            double v = 0.0;
            if (parse_real(f[0].b, f[0].e, v) != NumberError::none) {  // a header line
                header_seen_ = true;
                continue;
            }
        }
        return true;
    }
    return false;
}

inline void LogTicks::check_native_time(double t) {
    const double t1 = spec_.t1_s;
    const double expect = static_cast<double>(row_) * t1;
    if (!(std::abs(t - expect) <= kTimeTol * t1)) native_time_problem(t);
    prev_time_ = time_;
    time_ = t;
}

bool LogTicks::next_increments(LogTick& t) {
    static constexpr bool kReals[kNative] = {false, false, false, false, false, false, false};
    double v[kNative];
    std::int64_t unused[kNative];
    const char* b = nullptr;
    const char* e = nullptr;
    while (!ended_ && lines_.next(b, e)) {
        if (b == e) empty_line();
        ++row_;
        const double* row = v + 1;  // the row's six increments
        const char* tail = after_first_comma(b, e);
        const double* known = tail != nullptr ? rows_.find(tail, e) : nullptr;
        if (known != nullptr && fast_real_field(b, tail - 1, v[0])) {
            row = known;  // a row text seen before
            check_native_time(v[0]);
        } else if (scan_row(b, e, Separators::comma, kNative, kReals, v, unused, &memo_)) {
            check_native_time(v[0]);
            if (tail != nullptr) rows_.store(tail, e, row);
        } else {
            parse_native_exactly(b, e);
            row = values_.data();
        }
        const double mid = time_ - 0.5 * spec_.t1_s;
        if (!(mid < to_)) {
            ended_ = true;  // the window is complete: the rest of the log is not read
            break;
        }
        if (mid < from_) continue;
        if (!started_) start_record();
        t.row = row_;
        t.index = ++index_;
        t.time_s = last_time_ = time_;
        t.increment = Eigen::Map<const Array6>(row);
        if (!in_bounds(t.increment)) {
            std::memcpy(values_.data(), row, sizeof values_);  // the message quotes them
            check_bounds(t.increment);
        }
        sum_.add(t.increment);  // compensated: exact to a rounding however long the log
        t.cumulative = sum_.value();
        return true;
    }
    return false;
}

void LogTicks::empty_line() const {
    fail(lines_.line(),
         std::string("empty line: expected a row of 7 fields ") + log_header(format_));
}

bool LogTicks::next_rows(LogTick& t) {
    const char* b = nullptr;
    const char* e = nullptr;
    while (!ended_ && data_line(b, e)) {
        ++row_;
        if (format_ == LogFormat::psins)
            parse_psins(b, e);
        else if (format_ == LogFormat::imu_text)
            parse_imu_text(b, e);
        else
            parse_native(b, e);
        const double mid = time_ - 0.5 * spec_.t1_s;
        if (!(mid < to_)) {
            ended_ = true;  // the window is complete: the rest of the log is not read
            break;
        }
        if (mid < from_) {
            prev_ = counts_;
            continue;
        }
        if (!started_) start_record();
        make_tick(t);
        return true;
    }
    return false;
}

void LogTicks::parse_native(const char* b, const char* e) {
    const bool counts = format_ == LogFormat::counts;
    static constexpr bool kCountsKinds[kNative] = {false, true, true, true, true, true, true};
    static constexpr bool kRealKinds[kNative] = {false, false, false, false, false, false, false};
    double reals[kNative];
    std::int64_t ints[kNative];
    if (scan_row(b, e, Separators::comma, kNative, counts ? kCountsKinds : kRealKinds, reals, ints,
                 &memo_)) {
        for (std::size_t i = 0; i < 6; ++i) {
            if (counts)
                counts_[i] = ints[i + 1];
            else
                values_[i] = reals[i + 1];
        }
        return check_native_time(reals[0]);
    }
    parse_native_exactly(b, e);
}

void LogTicks::parse_native_exactly(const char* b, const char* e) {
    const bool counts = format_ == LogFormat::counts;
    const char* const* names = counts ? kCountsNames : kIncrementsNames;
    Field f[kNative];
    const int n = split_fields(b, e, Separators::comma, f, kNative);
    if (n != kNative)
        fail(lines_.line(), std::to_string(n) + (n == 1 ? " field" : " fields") +
                                ", expected 7: " + log_header(format_));
    double t = 0.0;
    if (const NumberError err = parse_real(f[0].b, f[0].e, t); err != NumberError::none)
        fail(lines_.line(), number_problem(err, names[0], f[0], "a number (s)", "s"));
    for (int i = 0; i < 6; ++i) {
        const Field& x = f[i + 1];
        const auto k = static_cast<std::size_t>(i);
        const NumberError err =
            counts ? parse_integer(x.b, x.e, counts_[k]) : parse_real(x.b, x.e, values_[k]);
        if (err == NumberError::none) continue;
        const std::string unit = kIncrementsUnits[i + 1];
        fail(lines_.line(),
             counts ? number_problem(err, names[i + 1], x,
                                     err == NumberError::range
                                         ? "a 64-bit count; expected an integer (cumulative pulses)"
                                         : "an integer (cumulative pulses)",
                                     "")
                    : number_problem(err, names[i + 1], x, "a number (" + unit + ")", unit));
    }
    check_native_time(t);
}

void LogTicks::parse_imu_text(const char* b, const char* e) {
    static constexpr bool kKinds[kNative] = {false, false, false, false, false, false, false};
    double v[kNative];
    std::int64_t unused[kNative];
    if (!scan_row(b, e, Separators::blank_or_comma, kNative, kKinds, v, unused, &memo_))
        return parse_imu_text_exactly(b, e);
    check_text_time(v[0]);
    const double scale = spec_.rates ? spec_.t1_s : 1.0;
    for (std::size_t i = 0; i < 6; ++i) values_[i] = v[i + 1] * scale;
}

void LogTicks::parse_imu_text_exactly(const char* b, const char* e) {
    Field f[kNative];
    const int n = split_fields(b, e, Separators::blank_or_comma, f, kNative);
    if (n != kNative)
        fail(lines_.line(), std::to_string(n) + (n == 1 ? " field" : " fields") +
                                ", expected 7: time dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z (" +
                                (spec_.rates ? "s, rad/s, m/s^2" : "s, rad, m/s") +
                                "), separated by spaces or commas");
    double v[kNative];
    for (int i = 0; i < kNative; ++i)
        if (const NumberError err = parse_real(f[i].b, f[i].e, v[i]); err != NumberError::none)
            fail(lines_.line(), std::string(kTextNames[i]) + " = " + quoted(f[i].b, f[i].e) +
                                    ": expected a finite number");
    check_text_time(v[0]);
    const double scale = spec_.rates ? spec_.t1_s : 1.0;
    for (std::size_t i = 0; i < 6; ++i) values_[i] = v[i + 1] * scale;
}

void LogTicks::parse_psins(const char* b, const char* e) {
    static constexpr bool kKinds[7] = {true, true, true, true, true, true, true};
    double unused[7];
    std::int64_t v[7];
    if (scan_row(b, e, Separators::blank, columns_, kKinds, unused, v)) {
        for (std::size_t i = 0; i < 6; ++i) counts_[i] = v[i];
        if (columns_ == 7 && __builtin_add_overflow(dither_us_, v[6], &dither_us_))
            fail(lines_.line(), "dt_us = " + std::to_string(v[6]) +
                                    ": the time dither overflows; expected microseconds");
        return psins_row_done();
    }
    parse_psins_exactly(b, e);
}

void LogTicks::parse_psins_exactly(const char* b, const char* e) {
    Field f[7];
    const int n = split_fields(b, e, Separators::blank, f, 7);
    if (n != columns_)
        fail(lines_.line(), std::to_string(n) + (n == 1 ? " number" : " numbers") + ", expected " +
                                std::to_string(columns_) +
                                " like the header rows: gx gy gz ax ay az" +
                                (columns_ == 7 ? " dt_us" : "") + " (integer counts)");
    for (int i = 0; i < n; ++i) {
        std::int64_t v = 0;
        if (const NumberError err = parse_integer(f[i].b, f[i].e, v); err != NumberError::none)
            fail(lines_.line(), number_problem(err, kPsinsNames[i], f[i],
                                               err == NumberError::range
                                                   ? "a 64-bit count; expected an integer count"
                                                   : "an integer count",
                                               ""));
        if (i < 6)
            counts_[static_cast<std::size_t>(i)] = v;
        else if (__builtin_add_overflow(dither_us_, v, &dither_us_))
            fail(lines_.line(), "dt_us = " + quoted(f[i].b, f[i].e) +
                                    ": the time dither overflows; expected microseconds");
    }
    psins_row_done();
}

void LogTicks::psins_row_done() {
    for (std::size_t i = 0; i < 6; ++i)
        if (__builtin_add_overflow(running_[i], counts_[i], &running_[i]))
            fail(lines_.line(), std::string("the counts of ") + kPsinsNames[i] +
                                    " overflow a 64-bit sum at row " + std::to_string(row_) +
                                    "; expected the counts of an IMU");
    const double interval = 1e-3 * psins_.interval_ms;
    time_ = psins_.t0_s + tick_time(row_, interval) + 1e-6 * static_cast<double>(dither_us_);
}

// --- time ---------------------------------------------------------------------------------------

void LogTicks::native_time_problem(double t) const {
    const double t1 = spec_.t1_s;
    const double tol = kTimeTol * t1;
    const std::string n = std::to_string(row_);
    const std::string want = "expected t_s = " + num(tick_time(row_, t1)) + " = " + n + " * t1_s";
    const std::string where = " (row " + n + ", t1_s = " + num(t1) + " s)";
    if (row_ > 1 && t <= time_)
        fail(lines_.line(), "t_s = " + num(t) + " does not increase (previous row t_s = " +
                                num(time_) + "): " + want + where);
    const double m = std::round(t / t1);
    if (m > static_cast<double>(row_) && std::abs(t - m * t1) <= tol) {
        const double missing = m - static_cast<double>(row_);
        fail(lines_.line(), "gap: t_s = " + num(t) + " is tick " + num(m) + ", " + num(missing) +
                                (missing == 1.0 ? " tick" : " ticks") +
                                " of T1 missing before it: " + want + where);
    }
    fail(lines_.line(), "t_s = " + num(t) + ": " + want + " to within 1e-6 * t1_s" + where);
}

void LogTicks::check_text_time(double t) {
    const double t1 = spec_.t1_s;
    if (row_ > 1) {
        const double step = t - time_;
        if (!(step > 0.0) || step > kGap * t1 || std::abs(step - t1) > kJitter * t1)
            text_time_problem(*this, t, time_, t1);
    }
    prev_time_ = time_;
    time_ = t;
}

void LogTicks::check_bounds(const Array6& inc) const {
    if (in_bounds(inc)) return;
    const Array6 kLimit =
        (Array6() << kMaxAngle, kMaxAngle, kMaxAngle, kMaxVelocity, kMaxVelocity, kMaxVelocity)
            .finished();
    for (int i = 0; i < 6; ++i) {
        const double limit = kLimit[i];
        if (std::abs(inc[i]) <= limit) continue;
        const auto k = static_cast<std::size_t>(i);
        const bool integer = format_ == LogFormat::counts || format_ == LogFormat::psins;
        const char* name = format_ == LogFormat::imu_text ? kTextNames[i + 1]
                           : format_ == LogFormat::psins  ? kPsinsNames[i]
                           : format_ == LogFormat::counts ? kCountsNames[i + 1]
                                                          : kIncrementsNames[i + 1];
        fail(lines_.line(),
             std::string(name) + " = " + (integer ? std::to_string(counts_[k]) : num(values_[k])) +
                 ": an increment of " + num(inc[i]) + (i < 3 ? " rad" : " m/s") +
                 " in one row, beyond " + num(limit) +
                 "; expected the increment of one sample (row " + std::to_string(row_) + ")");
    }
}

// --- the record ---------------------------------------------------------------------------------

void LogTicks::start_record() {
    started_ = true;
    index_ = 0;
    first_time_ = time_;
    if (format_ == LogFormat::counts)
        base_ = prev_;  // the counts before the first tick (0 at t = 0)
    if (format_ == LogFormat::psins)
        for (std::size_t i = 0; i < 6; ++i) base_[i] = running_[i] - counts_[i];
    sum_ = IncrementSum{};
}

void LogTicks::make_tick(LogTick& t) {
    t.row = row_;
    t.index = ++index_;
    t.time_s = last_time_ = time_;
    Array6 inc, cum;
    if (format_ == LogFormat::counts || format_ == LogFormat::psins) {
        for (std::size_t i = 0; i < 6; ++i) {
            std::int64_t d = counts_[i], c = 0;
            const std::int64_t now = format_ == LogFormat::counts ? counts_[i] : running_[i];
            const bool over = (format_ == LogFormat::counts &&
                               __builtin_sub_overflow(counts_[i], prev_[i], &d)) ||
                              __builtin_sub_overflow(now, base_[i], &c);
            if (over)
                fail(lines_.line(), std::string(kCountsNames[i + 1]) + " = " +
                                        std::to_string(counts_[i]) +
                                        ": a step of more than 2^63 "
                                        "counts; expected the cumulative counts of an IMU");
            const int k = static_cast<int>(i);
            inc[k] = static_cast<double>(d) * weights_[k];
            cum[k] = static_cast<double>(c) * weights_[k];
        }
        prev_ = counts_;
        if (!in_bounds(inc)) check_bounds(inc);
    } else {
        inc = Eigen::Map<const Array6>(values_.data());
        if (!in_bounds(inc)) check_bounds(inc);
        sum_.add(inc);  // compensated: exact to a rounding however long the log
        cum = sum_.value();
    }
    if (format_ == LogFormat::counts || format_ == LogFormat::increments) {
        t.increment = inc;
        t.cumulative = cum;
        return;
    }
    for (int i = 0; i < 3; ++i) {  // the log's axes onto the body's
        const auto k = static_cast<std::size_t>(i);
        const double s = spec_.sign[k] < 0 ? -1.0 : 1.0;
        t.increment[i] = s * inc[spec_.axis[k]];
        t.increment[3 + i] = s * inc[3 + spec_.axis[k]];
        t.cumulative[i] = s * cum[spec_.axis[k]];
        t.cumulative[3 + i] = s * cum[3 + spec_.axis[k]];
    }
}

void LogTicks::rewind(const LogWindow& window) {
    lines_.rewind();
    set_window(window);
    meta_.clear();
    header_seen_ = false;
    row_ = index_ = 0;
    time_ = prev_time_ = first_time_ = last_time_ = 0.0;
    dither_us_ = 0;
    counts_ = base_ = prev_ = running_ = {};
    started_ = ended_ = false;
    read_head();
}

}  // namespace sinsalign::io
