// Progress of a long command (montecarlo, sweep; issue 15) on standard error: the percentage,
// the rate (runs/s) and the time remaining. On a terminal a live line rewritten with '\r'
// (at most 5 times a second); otherwise (a log file, a batch job) a plain line every
// `log_interval_s` seconds (5 s by default). Quiet: nothing at all. Nothing is ever written to
// standard output, so `--json -` stays clean.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace sinsalign::io {

class Progress {
  public:
    /// `label` starts each line ("montecarlo", "sweep"), `unit` names what is counted ("runs").
    Progress(std::string label, long total, std::string unit = "runs", bool quiet = false,
             double log_interval_s = 5.0, std::FILE* out = stderr);
    /// Forces the terminal mode on or off (tests).
    void set_terminal(bool tty) noexcept { tty_ = tty; }
    /// `done` of `total` are finished. Cheap when nothing is due.
    void update(long done);
    /// The final line (newline on a terminal); `stopped` says the command was interrupted.
    void finish(long done, bool stopped = false);
    double elapsed_s() const;
    /// The text of the line for `done` at `elapsed` seconds (no '\r', no newline).
    std::string line(long done, double elapsed) const;

  private:
    std::string label_, unit_;
    long total_;
    bool quiet_;
    bool tty_;
    double interval_s_;
    std::FILE* out_;
    std::chrono::steady_clock::time_point t0_;
    double last_print_s_ = -1e300;
    bool printed_live_ = false;
};

}  // namespace sinsalign::io
