// Raw sensor logs (docs/raw_log.md): reading rows per second (the issue asks for at least a
// million), aligning on a log, and writing one while simulating. The logs are the seed's 600 s
// run (600 000 rows), written once into the temporary directory and removed at exit; reading
// goes through the page cache, so this measures parsing, not the disk.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <ostream>
#include <streambuf>
#include <string>

#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"

using namespace sinsalign;
using io::LogFormat;

namespace {

const Scenario& seed() {
    static const Scenario s =
        io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
    return s;
}

/// The seed's raw log in one format, written on first use and removed at exit.
class LogFile {
  public:
    explicit LogFile(LogFormat f)
        : path_((std::filesystem::temp_directory_path() /
                 ("sinsalign_bench_" + std::to_string(::getpid()) + "_" + io::log_format_name(f) +
                  ".csv"))
                    .string()) {
        io::write_raw_log(seed(), "seed.toml", path_, f);
        bytes_ = static_cast<std::int64_t>(std::filesystem::file_size(path_));
    }
    ~LogFile() {
        std::error_code ec;
        std::filesystem::remove(path_, ec);
    }
    const std::string& path() const { return path_; }
    std::int64_t bytes() const { return bytes_; }

  private:
    std::string path_;
    std::int64_t bytes_ = 0;
};

const LogFile& log_file(LogFormat f) {
    static const LogFile counts(LogFormat::counts);
    static const LogFile increments(LogFormat::increments);
    return f == LogFormat::counts ? counts : increments;
}

void read_all(benchmark::State& state, LogFormat f) {
    const LogFile& file = log_file(f);
    std::int64_t rows = 0;
    for (auto _ : state) {
        io::LogSpec spec;
        spec.format = f;
        spec.t1_s = seed().timing.sample_period_s;
        spec.pulses = seed().pulses;
        io::LogTicks r(file.path(), spec);
        io::LogTick t;
        while (r.next(t)) benchmark::DoNotOptimize(t.cumulative);
        rows += r.rows();
    }
    state.SetItemsProcessed(rows);  // items/s = rows/s
    state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * file.bytes());
}

void BM_ReadCountsLog(benchmark::State& state) { read_all(state, LogFormat::counts); }
void BM_ReadIncrementsLog(benchmark::State& state) { read_all(state, LogFormat::increments); }

void align_on_log(benchmark::State& state, LogFormat f) {
    const LogFile& file = log_file(f);
    for (auto _ : state) benchmark::DoNotOptimize(io::align_from_log(seed(), file.path(), f));
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            seed().timing.ticks_t1());
}

void BM_AlignFromCountsLog(benchmark::State& state) { align_on_log(state, LogFormat::counts); }
void BM_AlignFromIncrementsLog(benchmark::State& state) {
    align_on_log(state, LogFormat::increments);
}

/// A stream that drops what it gets: the cost of formatting the rows alone.
struct NullBuf : std::streambuf {
    std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
    int overflow(int c) override { return c; }
};

void write_log(benchmark::State& state, LogFormat f) {
    NullBuf buf;
    std::ostream os(&buf);
    for (auto _ : state) {
        io::LogWriter w(os, f, seed(), "seed.toml");
        benchmark::DoNotOptimize(io::simulate_with_log(seed(), w));
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            seed().timing.ticks_t1());
}

void BM_SimulateAndWriteCountsLog(benchmark::State& state) { write_log(state, LogFormat::counts); }
void BM_SimulateAndWriteIncrementsLog(benchmark::State& state) {
    write_log(state, LogFormat::increments);
}

}  // namespace

BENCHMARK(BM_ReadCountsLog)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadIncrementsLog)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AlignFromCountsLog)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AlignFromIncrementsLog)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulateAndWriteCountsLog)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulateAndWriteIncrementsLog)->Unit(benchmark::kMillisecond);
