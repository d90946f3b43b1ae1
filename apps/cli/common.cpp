#include "common.hpp"

#include <charconv>

#include "io/errors.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/dispersion.hpp"

namespace sinsalign::cli {

void add_run_options(CLI::App* sub, RunChoice& c, bool with_method, bool with_run) {
    sub->add_option("--seed", c.seed,
                    "seed of the random sensor errors and random sway (0 to 2^64-1; default 0): "
                    "the same seed gives the same bits")
        ->capture_default_str();
    if (with_run)
        sub->add_option("--run", c.run,
                        "replay run K of the Monte Carlo campaign --seed: its dispersed values and "
                        "its random stream (docs/montecarlo.md)");
    if (with_method)
        sub->add_option("--method", c.method,
                        "alignment method (docs/methods.md); default luenberger, the seed's")
            ->check(CLI::IsMember(method_names()));
}

std::uint64_t parse_seed(const std::string& text, const std::string& what) {
    std::uint64_t v = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, v);
    if (text.empty() || ec != std::errc() || ptr != end)
        throw io::InputError(what + " " + text +
                             ": must be a decimal integer in [0, 18446744073709551615]");
    return v;
}

RunOptions run_options(const RunChoice& c, Scenario& s, bool keep_history) {
    RunOptions o;
    o.method = c.method;
    o.seed = parse_seed(c.seed, "--seed");
    o.keep_history = keep_history;
    if (c.run >= 0) {
        if (c.run > 10000000)
            throw io::InputError("--run " + std::to_string(c.run) + ": must be in [0, 10000000]");
        o.run_index = c.run;
        Rng rng(run_stream_seed(o.seed, static_cast<std::uint64_t>(c.run)));
        s = apply_dispersion(s, sample_dispersion(s, rng));
    } else if (c.run != -1) {
        throw io::InputError("--run " + std::to_string(c.run) + ": must be in [0, 10000000]");
    }
    return o;
}

}  // namespace sinsalign::cli
