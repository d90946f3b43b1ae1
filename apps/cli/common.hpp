// What the subcommands share: the options that pick a run (--method, --seed, --run) and their
// parsing. Each subcommand lives in its own file and registers itself from main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "io/plot_style.hpp"
#include "io/sensor_log.hpp"
#include "sinsalign/sim/scenario.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::cli {

/// The options every simulating command has.
struct RunChoice {
    std::string method = "luenberger";
    std::string seed = "0";
    std::string run;  ///< --run K as given ("" = not given)
};

/// --json, --csv, --plot, --plot-format and -q of a command that writes its results, as given;
/// a command's options derive from it.
struct OutputChoice {
    std::string json;
    std::string csv;
    std::string plot;
    io::PlotStyle plot_style;
    bool quiet = false;
};

/// The help lines of --json, --csv and --plot: each command words them for itself.
struct OutputHelp {
    std::string json;
    std::string csv;
    std::string plot;
};

/// Adds --json, --csv, --plot and --plot-format to a subcommand (-q words its help for itself).
void add_output_options(CLI::App* sub, OutputChoice& c, const OutputHelp& help);

/// --from, --to, --window of a command that reads a log, as given.
struct LogWindowChoice {
    std::string from;
    std::string to;
    std::string window;  ///< "" or "auto"
    bool any() const { return !from.empty() || !to.empty() || !window.empty(); }
};

/// --data LOG, --data-format F and --force of a command that reads a recorded log, as given.
struct LogDataChoice {
    std::string data;  ///< raw sensor log (docs/raw_log.md); "" = simulate
    std::string data_format = "auto";
    bool force = false;  ///< metadata and physics mismatches of --data: warnings
};

/// The help lines of --data, --data-format and --force: each command words them for itself.
struct LogDataHelp {
    std::string data;
    std::string data_format;
    std::string force;
};

/// Adds --data LOG, --data-format (auto, counts, increments, imu-text, psins) and --force to a
/// subcommand.
void add_data_options(CLI::App* sub, LogDataChoice& c, const LogDataHelp& help);

/// The log options of the choice: the parsed --data-format and --force.
io::LogOptions log_options(const LogDataChoice& c);

/// Prints each warning of a log's checks to standard error ("sinsalign: warning: ...").
void print_log_warnings(const io::LogReport& log);

/// Adds --from S, --to S (the log's own time) and --window auto to a subcommand.
void add_window_options(CLI::App* sub, LogWindowChoice& c);

/// The choice into the log options: finite decimal seconds, from < to; `command` names it in the
/// messages ("align: --from 1e400: must be a finite number of seconds (log time)").
void apply_window(const LogWindowChoice& c, const std::string& command, io::LogOptions& lo);

/// Adds --seed (and --run and --method where asked) to a subcommand.
void add_run_options(CLI::App* sub, RunChoice& c, bool with_method, bool with_run);

/// A seed: a decimal integer in [0, 2^64 − 1], nothing else (no sign, no wrap-around); `what`
/// names the option in the message.
std::uint64_t parse_seed(const std::string& text, const std::string& what);

/// An integer option: decimal digits only, in [lo, hi] — no sign, no base prefix (CLI11 reads
/// "010" as octal 8 and "0x10" as 16), no exponent, no clamping. `what` names the option;
/// `tail` explains the range: "montecarlo: --runs 1e3: must be a decimal integer in [1,
/// 10000000]".
long parse_integer(const std::string& text, const std::string& what, long lo, long hi,
                   const std::string& tail = "");

/// The run options of a choice; with --run K the scenario is replaced by run K's dispersed
/// values (a replay of Monte Carlo run K of campaign --seed).
RunOptions run_options(const RunChoice& c, Scenario& s, bool keep_history);

using Action = std::function<int()>;

/// Adds the subcommand `name` to `app` and a new Options its options parse into; when it is the
/// parsed subcommand, `action` becomes run(options) (main calls it inside its error handling).
/// Returns both, for the command's own options.
template <class Options, class Run>
std::pair<CLI::App*, std::shared_ptr<Options>> add_command(CLI::App& app, Action& action,
                                                           const std::string& name,
                                                           const std::string& description,
                                                           Run run) {
    auto o = std::make_shared<Options>();
    CLI::App* sub = app.add_subcommand(name, description);
    sub->callback([o, run, &action] { action = [o, run] { return run(*o); }; });
    return {sub, o};
}

void add_align_command(CLI::App& app, Action& action);       // align.cpp
void add_simulate_command(CLI::App& app, Action& action);    // simulate.cpp
void add_filters_command(CLI::App& app, Action& action);     // filters.cpp
void add_fly_command(CLI::App& app, Action& action);         // fly.cpp
void add_montecarlo_command(CLI::App& app, Action& action);  // montecarlo.cpp
void add_compare_command(CLI::App& app, Action& action);     // compare.cpp
void add_init_command(CLI::App& app, Action& action);        // init.cpp
void add_check_command(CLI::App& app, Action& action);       // check.cpp
void add_sweep_command(CLI::App& app, Action& action);       // sweep.cpp
void add_noise_command(CLI::App& app, Action& action);       // noise.cpp

}  // namespace sinsalign::cli
