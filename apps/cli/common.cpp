#include "common.hpp"

#include <charconv>
#include <cmath>
#include <iostream>

#include "io/errors.hpp"
#include "plot_options.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/dispersion.hpp"
#include "sinsalign/sim/montecarlo.hpp"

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

void add_data_options(CLI::App* sub, LogDataChoice& c, const LogDataHelp& help) {
    sub->add_option("--data", c.data, help.data);
    sub->add_option("--data-format", c.data_format, help.data_format)
        ->check(CLI::IsMember({"auto", "counts", "increments", "imu-text", "psins"}));
    sub->add_flag("--force", c.force, help.force);
}

io::LogOptions log_options(const LogDataChoice& c) {
    io::LogOptions lo;
    lo.format = io::parse_log_format(c.data_format);
    lo.force = c.force;
    return lo;
}

void print_log_warnings(const io::LogReport& log) {
    for (const std::string& w : log.warnings) std::cerr << "sinsalign: warning: " << w << '\n';
}

void add_output_options(CLI::App* sub, OutputChoice& c, const OutputHelp& help) {
    sub->add_option("--json", c.json, help.json);
    sub->add_option("--csv", c.csv, help.csv);
    sub->add_option("--plot", c.plot, help.plot);
    add_plot_format_option(sub, c.plot_style);
}

void add_window_options(CLI::App* sub, LogWindowChoice& c) {
    sub->add_option("--from", c.from,
                    "with --data: the record starts at this time of the log (s, its own time "
                    "stamps; psins: t0 + k x interval)");
    sub->add_option("--to", c.to, "with --data: the record ends at this time of the log (s)");
    sub->add_option("--window", c.window,
                    "with --data: auto = the longest static stretch of the log (at least 120 s, "
                    "found from the readings; inside --from/--to when given)")
        ->check(CLI::IsMember({"auto"}));
}

namespace {
double window_time(const std::string& text, const std::string& what) {
    double v = 0.0;
    const char* b = text.data();
    const char* e = b + text.size();
    const auto r = std::from_chars(b, e, v);
    if (text.empty() || r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
        throw io::InputError(what + " " + text +
                             ": must be a finite number of seconds (the log's own time)");
    return v;
}
}  // namespace

void apply_window(const LogWindowChoice& c, const std::string& command, io::LogOptions& lo) {
    if (!c.from.empty()) lo.window.from_s = window_time(c.from, command + ": --from");
    if (!c.to.empty()) lo.window.to_s = window_time(c.to, command + ": --to");
    if (lo.window.from_s && lo.window.to_s && !(*lo.window.from_s < *lo.window.to_s))
        throw io::InputError(command + ": --from " + c.from + " --to " + c.to +
                             ": the window must end after it starts");
    lo.auto_window = c.window == "auto";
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

long parse_integer(const std::string& text, const std::string& what, long lo, long hi,
                   const std::string& tail) {
    long v = 0;
    const char* end = text.data() + text.size();
    const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
    const auto [ptr, ec] = std::from_chars(text.data(), end, v);
    if (!digits || ec != std::errc() || ptr != end || v < lo || v > hi)
        throw io::InputError(what + " " + io::printable(text, 60) +
                             ": must be a decimal integer in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]" + tail);
    return v;
}

RunOptions run_options(const RunChoice& c, Scenario& s, bool keep_history) {
    RunOptions o;
    o.method = c.method;
    o.seed = parse_seed(c.seed, "--seed");
    o.keep_history = keep_history;
    if (!c.run.empty()) {
        o.run_index = parse_integer(c.run, "--run", 0, kMaxCampaignRuns);
        Rng rng(run_stream_seed(o.seed, static_cast<std::uint64_t>(o.run_index)));
        s = apply_dispersion(s, sample_dispersion(s, rng), o.seed, o.run_index);
    }
    return o;
}

}  // namespace sinsalign::cli
