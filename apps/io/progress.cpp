#include "io/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <utility>

namespace sinsalign::io {

Progress::Progress(std::string label, long total, std::string unit, bool quiet,
                   double log_interval_s, std::FILE* out)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      quiet_(quiet),
      tty_(out != nullptr && ::isatty(::fileno(out)) != 0),
      interval_s_(log_interval_s),
      out_(out),
      t0_(std::chrono::steady_clock::now()) {}

double Progress::elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

namespace {
std::string duration_text(double s) {
    char buf[32];
    if (!std::isfinite(s) || s < 0) return "?";
    const long t = std::lround(s);
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
    else if (t >= 60)
        std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%lds", t);
    return buf;
}
}  // namespace

std::string Progress::line(long done, double elapsed) const {
    const double pct =
        total_ > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0;
    const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
    const double left = rate > 0.0 ? static_cast<double>(total_ - done) / rate : -1.0;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %5.1f%% %ld/%ld %s, %.1f %s/s, %s left", label_.c_str(),
                  pct, done, total_, unit_.c_str(), rate, unit_.c_str(),
                  done >= total_ ? "0s" : duration_text(left).c_str());
    return buf;
}

void Progress::update(long done) {
    if (quiet_ || out_ == nullptr) return;
    const double now = elapsed_s();
    const double every = tty_ ? 0.2 : interval_s_;
    if (now - last_print_s_ < every) return;
    last_print_s_ = now;
    if (tty_) {
        std::fprintf(out_, "\r%s\x1b[K", line(done, now).c_str());
        printed_live_ = true;
    } else {
        std::fprintf(out_, "%s\n", line(done, now).c_str());
    }
    std::fflush(out_);
}

void Progress::finish(long done, bool stopped) {
    if (quiet_ || out_ == nullptr) return;
    const double now = elapsed_s();
    std::string text = line(done, now);
    if (stopped) text += " (interrupted)";
    if (tty_)
        std::fprintf(out_, "\r%s\x1b[K\n", text.c_str());
    else
        std::fprintf(out_, "%s\n", text.c_str());
    std::fflush(out_);
}

}  // namespace sinsalign::io
