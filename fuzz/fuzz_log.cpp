// libFuzzer target: the raw sensor log reader (io::LogTicks over the one line reader: comment and
// metadata lines, the header, every row). The input is the whole file, given to the reader through
// a memfd; every input must be read to its end (at most 100000 rows) or refused with a one-line
// InputError. SINSALIGN_FUZZ_STATS=1 prints the count of each outcome at exit. See fuzz/README.md.
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "io/errors.hpp"
#include "io/sensor_log.hpp"

namespace {

struct Outcomes {
    long accepted = 0, refused = 0;
    ~Outcomes() {
        if (std::getenv("SINSALIGN_FUZZ_STATS") != nullptr)
            std::fprintf(stderr,
                         "fuzz_log outcomes: %ld inputs: %ld accepted, %ld refused (InputError), "
                         "0 crashes\n",
                         accepted + refused, accepted, refused);
    }
} outcomes;

int memory_file() {
    static const int fd = ::memfd_create("sinsalign-fuzz-log", MFD_CLOEXEC);
    if (fd < 0) {
        std::perror("memfd_create");
        std::abort();
    }
    return fd;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const int fd = memory_file();
    if (::ftruncate(fd, 0) != 0 ||
        (size > 0 && ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size)))
        std::abort();
    const std::string path = "/proc/self/fd/" + std::to_string(fd);
    // the first byte picks the requested format, so that a mismatch is exercised too
    // ('t' imu-text, 'p' psins; '%' and anything else: auto, which knows psins by its first line)
    const char first = size > 0 ? static_cast<char>(data[0]) : '\0';
    const auto format = first == 'c'   ? sinsalign::io::LogFormat::counts
                        : first == 'i' ? sinsalign::io::LogFormat::increments
                        : first == 't' ? sinsalign::io::LogFormat::imu_text
                        : first == 'p' ? sinsalign::io::LogFormat::psins
                                       : sinsalign::io::LogFormat::automatic;
    try {
        sinsalign::io::LogSpec spec;
        spec.format = format;
        spec.t1_s = 0.001;
        spec.pulses = {4.84813681109536e-07, 1e-3};
        sinsalign::io::LogTicks r(path, spec);
        sinsalign::io::LogTick t;
        // the physics checks on whatever the reader accepts (NaN-safe, bounded; the mounting, the
        // time base, the auto window's search)
        sinsalign::AlignmentConfig config;
        config.latitude_rad = 0.785398;
        config.timing.sample_period_s = spec.t1_s;
        sinsalign::LogChecker checker(config);
        checker.find_glitches();
        for (long rows = 0; rows < 100000 && r.next(t); ++rows) checker.add(t.cumulative, t.time_s);
        const sinsalign::LogCheckResult c = checker.finish();
        for (const auto& f : c.findings)
            if (f.message.empty()) std::abort();
        if (const auto g = checker.worst_glitch(); g && g->message.empty()) std::abort();
        (void)checker.longest_static_stretch(1.0);
        ++outcomes.accepted;
    } catch (const sinsalign::io::InputError& e) {
        for (const char* p = e.what(); *p != '\0'; ++p)
            if (static_cast<unsigned char>(*p) < 0x20) std::abort();
        ++outcomes.refused;
    }
    return 0;
}
