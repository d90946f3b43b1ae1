// `sinsalign montecarlo FILE --runs N --seed S [--threads K] [--json OUT] [--csv RUNS] [--plot
// DIR]` (issue 6): a Monte Carlo campaign of the scenario's [dispersion] and random sensor errors
// (docs/montecarlo.md). Registered from main.cpp by add_montecarlo_command; the action it stores
// runs inside main's error handling (InputError, std::invalid_argument -> exit 2).
#include <CLI/CLI.hpp>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/montecarlo_report.hpp"
#include "io/output.hpp"
#include "io/plot_style.hpp"
#include "io/progress.hpp"
#include "io/scenario_toml.hpp"
#include "mpi/mpi_campaign.hpp"
#include "plot_options.hpp"
#include "sinsalign/estimator/methods/registry.hpp"

namespace sinsalign::cli {

namespace {

struct MonteCarloOptions : OutputChoice {
    std::string file;
    std::string runs;  ///< the integer options as given (parse_integer)
    std::string seed;
    std::string threads = "0";
    std::string lanes = "0";
    std::string method = "luenberger";
};

/// The campaign the options ask for: --runs, --seed, --threads, --lanes parsed, --method.
CampaignOptions campaign_options(const MonteCarloOptions& o) {
    CampaignOptions co;
    co.seed = parse_seed(o.seed, "montecarlo: --seed");
    co.runs = parse_integer(o.runs, "montecarlo: --runs", 1, kMaxCampaignRuns);
    co.threads = static_cast<int>(
        parse_integer(o.threads, "montecarlo: --threads", 0, 1024, " (0 = all cores)"));
    co.batch = static_cast<int>(parse_integer(o.lanes, "montecarlo: --lanes", 0, kMcBatchLanes,
                                              " (0 = " + std::to_string(kMcBatchLanes) + ")"));
    co.method = o.method;
    return co;
}

/// Every output of the command, or none (issue 21, F4): the CSVs are streams that the
/// campaign writes run by run in index order (McRunStream), the JSON summaries are written at
/// commit from what the campaign leaves at its end (`summary`), so no run is kept in memory.
/// The outputs are added in the order of the options, as before the streaming.
struct MonteCarloOutputs {
    io::OutputTransaction out;
    std::vector<std::ostream*> csv;
    std::function<nlohmann::ordered_json()> summary;  ///< set once the campaign is done

    MonteCarloOutputs(const MonteCarloOptions& o) {
        out.forbid_inputs({o.file});
        const auto json = [this](std::ostream& os) { os << summary().dump(2) << '\n'; };
        if (!o.json.empty()) out.add(o.json, json);
        if (!o.csv.empty()) csv.push_back(&out.add_stream(o.csv));
        if (!o.plot.empty()) {  // plot_with_tool_styled, with runs.csv streamed
            const std::string csv_path = o.plot + "/runs.csv", json_path = o.plot + "/summary.json";
            out.add_directory(o.plot);
            csv.push_back(&out.add_stream(csv_path));
            out.add(json_path, json);
            const std::vector<std::string> options =
                io::plot_style_args({o.plot_style.format, io::scenario_title(o.file)});
            out.after_commit([csv_path, json_path, dir = o.plot, options] {
                io::run_plot_tool("plot_montecarlo.py", {csv_path, json_path, dir}, options);
            });
        }
    }
};

/// The table (unless quiet), then --json, --csv and --plot: every output, or none.
void write_montecarlo_outputs(const MonteCarloOptions& o, const Scenario& s, const Campaign& c,
                              const io::McNedStats& ned, MonteCarloOutputs& outputs,
                              double elapsed) {
    outputs.summary = [&]() {
        auto j = io::montecarlo_json(s, c, &ned);
        if (c.partial) {  // interrupted: the summary of runs 0..k-1, k = "runs"
            j["partial"] = true;
            j["requested_runs"] = c.requested_runs;
        }
        j["scenario_file"] = o.file;
        return j;
    };
    const Site site = s.site();  // for the heading, pitch, roll errors
    if (!o.quiet && o.json != "-") {
        io::print_montecarlo_table(std::cout, c, &site, &ned);
        std::printf("%ld runs in %.3f s on %d threads x %d ranks (%.1f runs/s)%s\n", c.runs,
                    elapsed, c.threads, mpi::size(), static_cast<double>(c.runs) / elapsed,
                    c.partial ? " [interrupted: partial summary]" : "");
    }
    outputs.out.commit();
}

int run_montecarlo(const MonteCarloOptions& o) {
    // Progress (io/progress.hpp) and interruption (io/interrupt.hpp): SIGINT / SIGTERM stop the
    // campaign between runs; the summary of the finished prefix is written, marked partial. From
    // the start, so that a signal during the set-up has the documented outcome too.
    io::install_interrupt_handlers();
    const Scenario s = io::load_scenario(o.file);
    io::require_truth(s, o.file, "montecarlo");
    CampaignOptions co = campaign_options(o);
    const long runs = co.runs;
    const std::vector<std::string> inputs = {o.file};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    // on every rank: a refusal on rank 0 alone would leave the others waiting for it
    io::check_output_directory(o.plot, {"runs.csv", "summary.json"}, inputs);
    const bool root = mpi::is_root();  // only rank 0 prints and writes (mpi_campaign.hpp)
    std::optional<MonteCarloOutputs> outputs;
    if (root) outputs.emplace(o);
    const Site site = s.site();
    io::McRunStream stream(site, root ? outputs->csv : std::vector<std::ostream*>{});
    co.keep_runs = false;  // the runs go through `stream` in index order, none is kept
    co.sink = [&stream](const McRun& r) { stream(r); };

    io::Progress bar("montecarlo", runs, "runs", o.quiet || !root);
    // under MPI rank 0 sees its own share: shown scaled to the whole campaign
    const ProgressCallback progress = [&bar, runs](long done, long total) {
        bar.update(total > 0 ? done * runs / total : done);
    };
    int stop_signal = 0;
    const Campaign c = mpi::run_campaign(s, co, progress, &stop_signal);
    io::end_interruptible();  // from here a signal removes the outputs' temporary files and ends
    const double elapsed = bar.elapsed_s();
    // 128 + the signal when the summary is partial, the same on every rank
    const int status = mpi::broadcast_int(root && c.partial ? 128 + stop_signal : 0);
    if (!root) return status;
    bar.finish(c.runs, c.partial);
    if (c.runs == 0) {  // F12: no run finished, so there is no summary to write (docs)
        std::fprintf(stderr, "montecarlo: interrupted before any run finished; nothing written\n");
        return status;  // the transaction removes the CSVs' temporary files
    }
    write_montecarlo_outputs(o, s, c, stream.ned_statistics(), *outputs, elapsed);
    return status;
}

}  // namespace

/// Registers `montecarlo` on `app`; when it is the parsed subcommand, `action` becomes the
/// function that runs it (it throws io::InputError / std::invalid_argument on bad input).
void add_montecarlo_command(CLI::App& app, Action& action) {
    // under MPI an interrupted rank ends once its outputs are written (mpi::end_interrupted)
    const auto [mc, o] = add_command<MonteCarloOptions>(
        app, action, "montecarlo",
        "Monte Carlo campaign: dispersion and random sensor errors, error statistics",
        [](const MonteCarloOptions& c) { return mpi::end_interrupted(run_montecarlo(c)); });
    mc->add_option("FILE", o->file, "scenario file (TOML) with a [dispersion] table")->required();
    mc->add_option("--runs", o->runs, "number of runs N (1 to 10^7)")->required();
    mc->add_option("--seed", o->seed, "campaign seed S (0 to 2^64-1); run k depends on (S, k) only")
        ->required();
    mc->add_option("--threads", o->threads, "worker threads (default 0 = all cores)");
    mc->add_option("--lanes", o->lanes,
                   "runs per lock-step SIMD batch (1 = the scalar path; default 0 = 8); the "
                   "numbers never depend on it");
    add_output_options(
        mc, *o,
        {"write the summary as JSON ('-' = standard output)", "write one row per run as CSV",
         "draw histograms and scatter plots into this directory"});
    mc->add_flag("-q,--quiet", o->quiet, "do not print the table nor the progress");
    mc->add_option("--method", o->method,
                   "alignment method of every run (docs/methods.md); default luenberger")
        ->check(CLI::IsMember(method_names()));
}

}  // namespace sinsalign::cli
