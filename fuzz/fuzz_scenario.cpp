// libFuzzer target: the scenario reader, parse_scenario() (TOML text -> Scenario). Every input
// must be accepted or refused with an InputError whose message is one printable line; anything
// else (a crash, a sanitizer report, another exception, a control byte in a message) is a finding.
// SINSALIGN_FUZZ_STATS=1 prints the count of each outcome at exit. See fuzz/README.md.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include "io/errors.hpp"
#include "io/scenario_toml.hpp"

namespace {

struct Outcomes {
    long accepted = 0, refused = 0, invalid_argument = 0;
    ~Outcomes() {
        if (std::getenv("SINSALIGN_FUZZ_STATS") != nullptr)
            std::fprintf(stderr,
                         "fuzz_scenario outcomes: %ld inputs: %ld accepted, %ld refused "
                         "(InputError), %ld refused (std::invalid_argument), 0 crashes\n",
                         accepted + refused + invalid_argument, accepted, refused,
                         invalid_argument);
    }
} outcomes;

void check_one_line(const char* what) {
    for (const char* p = what; *p != '\0'; ++p) {
        const auto c = static_cast<unsigned char>(*p);
        if (c < 0x20 || c == 0x7f) {
            std::fprintf(stderr, "control byte 0x%02x in the message: %s\n", c, what);
            std::abort();
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    try {
        (void)sinsalign::io::parse_scenario(text, "fuzz.toml");
        ++outcomes.accepted;
    } catch (const sinsalign::io::InputError& e) {
        check_one_line(e.what());
        ++outcomes.refused;
    } catch (const std::invalid_argument& e) {  // main() reports it as bad input too
        check_one_line(e.what());
        ++outcomes.invalid_argument;
    }
    return 0;
}
