// The imu-text log format (docs/raw_log.md): a foreign IMU's rows "time dθx dθy dθz dvx dvy dvz"
// (s, rad, m/s; or rates in rad/s, m/s² with [imu] rows = "rates"), separated by white space or
// commas, '#' comments, no header needed, any start time (GPS seconds of the week), a step of T1
// with jitter up to 1 %. The IMU's axes are mapped onto the body frame by the scenario's [imu]
// table. Streaming, like LogReader: one fixed buffer whatever the length.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "io/sensor_log.hpp"

namespace sinsalign::io {

class ImuTextReader {
  public:
    /// A step may differ from T1 by this fraction (jitter of the time stamps).
    static constexpr double kJitter = 0.01;
    /// A step beyond this many T1 is a gap.
    static constexpr double kGap = 1.5;

    ImuTextReader(const std::string& path, const ImuAxes& axes, double t1_s);
    ~ImuTextReader();
    ImuTextReader(const ImuTextReader&) = delete;
    ImuTextReader& operator=(const ImuTextReader&) = delete;

    /// Reads the next row (comments, blank lines and one header line before the first row are
    /// skipped); false at the end of the file. Damage throws InputError "path:line: ...".
    bool next();

    const std::string& path() const noexcept { return path_; }
    long tick() const noexcept { return n_; }
    long line() const noexcept { return line_; }
    /// The current row's time stamp (the log's own clock) and the first row's.
    double t_s() const noexcept { return t_; }
    double first_t_s() const noexcept { return t_first_; }
    /// The current row's increments in the body frame: dθ (rad), dv (m/s); rates times T1.
    const Array6& increments() const noexcept { return inc_; }
    /// The `# key = value` comment lines before the first row.
    const std::vector<LogMeta>& metadata() const noexcept { return meta_; }

    [[noreturn]] void fail(long line, const std::string& what) const;

  private:
    bool read_line(const char*& begin, const char*& end);
    void parse_row(const char* b, const char* e);
    void check_time(double t);

    std::string path_;
    std::FILE* file_ = nullptr;
    ImuAxes axes_;
    double t1_s_;
    std::vector<char> buf_;
    std::size_t pos_ = 0, end_ = 0;
    bool eof_ = false;
    bool header_seen_ = false;
    long line_ = 0;
    long n_ = 0;
    double t_ = 0.0, t_first_ = 0.0;
    Array6 inc_ = Array6::Zero();
    std::vector<LogMeta> meta_;
};

/// The one run path's source for an imu-text log: the body-frame increments summed into the
/// cumulative readings (IncrementSum). Exactly ticks_t1() rows, like LogSource.
class ImuTextSource final : public ReadingSource {
  public:
    ImuTextSource(ImuTextReader& reader, const AlignmentConfig& config);
    bool next(Array6& cumulative) override;

  private:
    ImuTextReader& r_;
    double t1_s_, duration_s_;
    long ticks_;
    IncrementSum sum_;
};

}  // namespace sinsalign::io
