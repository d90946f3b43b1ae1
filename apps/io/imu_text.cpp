#include "io/imu_text.hpp"

#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

namespace sinsalign::io {

namespace {

constexpr std::size_t kBuffer = std::size_t{1} << 20;  // 1 MiB, also the longest line
constexpr int kFields = 7;
constexpr const char* kNames[kFields] = {"time", "dtheta_x", "dtheta_y", "dtheta_z",
                                         "dv_x", "dv_y",     "dv_z"};

std::string num(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

bool is_space(char c) { return c == ' ' || c == '\t'; }

std::string shown(const char* b, const char* e) {
    const bool cut = e - b > 40;
    std::string s(b, cut ? b + 40 : e);
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    return "'" + s + (cut ? "...'" : "'");
}

/// Splits a row into fields at white space and commas (a comma with spaces around it is one
/// separator; two commas in a row leave an empty field). Returns the number of fields found.
int split(const char* b, const char* e, const char* (&fb)[kFields + 1],
          const char* (&fe)[kFields + 1]) {
    int n = 0;
    const char* p = b;
    while (p < e && is_space(*p)) ++p;
    while (p < e) {
        const char* q = p;
        while (q < e && !is_space(*q) && *q != ',') ++q;
        if (n <= kFields) {
            fb[n] = p;
            fe[n] = q;
        }
        ++n;
        while (q < e && is_space(*q)) ++q;
        if (q < e && *q == ',') {
            ++q;
            while (q < e && is_space(*q)) ++q;
            if (q == e) {  // a trailing comma: an empty last field
                if (n <= kFields) fb[n] = fe[n] = q;
                ++n;
            }
        }
        p = q;
    }
    return n;
}

bool parse_number(const char* b, const char* e, double& v) {
    if (b < e && *b == '+' && e - b > 1 && b[1] != '-') ++b;
    const auto r = std::from_chars(b, e, v);
    return r.ec == std::errc() && r.ptr == e && b < e && std::isfinite(v);
}

}  // namespace

ImuTextReader::ImuTextReader(const std::string& path, const ImuAxes& axes, double t1_s)
    : path_(path == "-" ? "standard input" : path), axes_(axes), t1_s_(t1_s), buf_(kBuffer) {
    if (path == "-") {
        file_ = stdin;
    } else {
        file_ = std::fopen(path.c_str(), "rb");
        if (file_ == nullptr)
            fail(0, std::string("cannot open file (") + std::strerror(errno) + ")");
    }
}

ImuTextReader::~ImuTextReader() {
    if (file_ != nullptr && file_ != stdin) std::fclose(file_);
}

void ImuTextReader::fail(long line, const std::string& what) const {
    throw InputError(line > 0 ? path_ + ":" + std::to_string(line) + ": " + what
                              : path_ + ": " + what);
}

bool ImuTextReader::read_line(const char*& begin, const char*& end) {
    for (;;) {
        char* base = buf_.data();
        if (pos_ < end_) {
            const void* nl = std::memchr(base + pos_, '\n', end_ - pos_);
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
        if (pos_ > 0) {
            std::memmove(base, base + pos_, end_ - pos_);
            end_ -= pos_;
            pos_ = 0;
        }
        if (end_ == buf_.size())
            fail(line_ + 1, "line longer than 1 MiB: expected rows of 7 numbers");
        const std::size_t got = std::fread(base + end_, 1, buf_.size() - end_, file_);
        if (got == 0) {
            if (std::ferror(file_))
                fail(0, std::string("read error (") + std::strerror(errno) + ")");
            eof_ = true;
        }
        end_ += got;
    }
}

bool ImuTextReader::next() {
    const char* b = nullptr;
    const char* e = nullptr;
    for (;;) {
        if (!read_line(b, e)) return false;
        if (line_ == 1 && e - b >= 3 && std::memcmp(b, "\xEF\xBB\xBF", 3) == 0) b += 3;  // BOM
        while (b < e && is_space(*b)) ++b;
        if (b < e && *b == '#') {
            if (n_ > 0) continue;
            // "# key = value" before the first row is metadata
            const char* p = b + 1;
            const char* q = e;
            while (p < q && is_space(*p)) ++p;
            while (q > p && is_space(q[-1])) --q;
            const char* k = p;
            while (p < q &&
                   (std::isalnum(static_cast<unsigned char>(*p)) || *p == '_' || *p == '.'))
                ++p;
            const char* ke = p;
            while (p < q && is_space(*p)) ++p;
            if (ke > k && p < q && *p == '=') {
                const char* v = p + 1;
                while (v < q && is_space(*v)) ++v;
                meta_.push_back({std::string(k, ke), std::string(v, q), line_});
            }
            continue;
        }
        if (const void* hash = std::memchr(b, '#', static_cast<std::size_t>(e - b)))
            e = static_cast<const char*>(hash);  // a comment after the row
        while (e > b && is_space(e[-1])) --e;
        if (b == e) continue;  // blank line
        if (n_ == 0 && !header_seen_) {
            // one header line before the first row: its first field is not a number
            const char* q = b;
            while (q < e && !is_space(*q) && *q != ',') ++q;
            double v = 0.0;
            if (!parse_number(b, q, v)) {
                header_seen_ = true;
                continue;
            }
        }
        break;
    }
    ++n_;
    parse_row(b, e);
    return true;
}

void ImuTextReader::parse_row(const char* b, const char* e) {
    const char* fb[kFields + 1];
    const char* fe[kFields + 1];
    const int n = split(b, e, fb, fe);
    if (n != kFields)
        fail(line_, std::to_string(n) + (n == 1 ? " field" : " fields") +
                        ", expected 7: time dtheta_x dtheta_y dtheta_z dv_x dv_y dv_z (" +
                        (axes_.rates ? "s, rad/s, m/s^2" : "s, rad, m/s") +
                        "), separated by spaces or commas");
    double v[kFields];
    for (int i = 0; i < kFields; ++i) {
        if (!parse_number(fb[i], fe[i], v[i]))
            fail(line_, std::string(kNames[i]) + " = " + shown(fb[i], fe[i]) +
                            ": expected a finite number");
    }
    check_time(v[0]);
    const double scale = axes_.rates ? t1_s_ : 1.0;
    for (int i = 0; i < 3; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double sign = axes_.sign[k] < 0 ? -1.0 : 1.0;
        inc_[i] = sign * v[1 + axes_.axis[k]] * scale;
        inc_[3 + i] = sign * v[4 + axes_.axis[k]] * scale;
    }
}

void ImuTextReader::check_time(double t) {
    if (n_ == 1) {
        t_first_ = t_ = t;
        return;
    }
    const double step = t - t_;
    const std::string prev = " (previous row time = " + num(t_) + "; t1_s = " + num(t1_s_) + " s)";
    if (!(step > 0.0))
        fail(line_, "time = " + num(t) + " does not increase" + prev +
                        ": expected steps of t1_s within 1 %");
    if (step > kGap * t1_s_) {
        const double missing = std::round(step / t1_s_) - 1.0;
        fail(line_, "gap: time = " + num(t) + " is " + num(step) +
                        " s after the previous row, about " + num(missing) +
                        (missing == 1.0 ? " row" : " rows") + " missing" + prev +
                        ": expected steps of t1_s within 1 %, a step > 1.5 t1_s is a gap");
    }
    if (std::abs(step - t1_s_) > kJitter * t1_s_)
        fail(line_, "time = " + num(t) + ": a step of " + num(step) + " s" + prev +
                        ": expected steps of t1_s within 1 % (jitter); another rate needs another "
                        "timing.t1_s");
    t_ = t;
}

ImuTextSource::ImuTextSource(ImuTextReader& reader, const AlignmentConfig& c)
    : r_(reader),
      t1_s_(c.timing.t1_s),
      duration_s_(c.timing.duration_s),
      ticks_(c.timing.ticks_t1()) {}

bool ImuTextSource::next(Array6& cumulative) {
    if (r_.tick() >= ticks_) {
        if (r_.next())
            r_.fail(r_.line(), "row " + std::to_string(r_.tick()) + " (time = " + num(r_.t_s()) +
                                   ") is beyond the scenario's end: expected " +
                                   std::to_string(ticks_) + " rows = timing.duration_s = " +
                                   num(duration_s_) + " s of t1_s = " + num(t1_s_) +
                                   " s; set timing.duration_s to the length to use");
        return false;
    }
    if (!r_.next())
        r_.fail(r_.line() + 1, "the log ends after " + std::to_string(r_.tick()) +
                                   " rows: expected " + std::to_string(ticks_) +
                                   " rows = timing.duration_s = " + num(duration_s_) +
                                   " s of t1_s = " + num(t1_s_) + " s");
    sum_.add(r_.increments());
    cumulative = sum_.value();
    return true;
}

}  // namespace sinsalign::io
