// `sinsalign sweep FILE --set KEY=V1,V2,... [--set KEY2=...] [--runs N] [--seed S] [--method M]
// [--threads K] [--json OUT] [--csv OUT] [--plot DIR] [-q]` (issue 15): the grid of every
// combination of the values; each point is the single run of the file with those values (what
// `align FILE --seed S` gives on the edited file), or a Monte Carlo campaign with --runs N.
// A KEY is a scenario key as in the TOML file ("site.latitude_deg", "body.alpha0_arcmin[1]" for
// one element of a vector key): the file's TOML table is edited and re-parsed by parse_scenario,
// so every point is validated with the reader's messages, all before the first run.
// Under MPI (mpi_campaign.hpp) single-run points are dealt out to the ranks and a point's
// campaign is spread over them; rank 0 writes. docs/montecarlo.md.
#include "io/sweep.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/output.hpp"
#include "io/progress.hpp"
#include "io/scenario_edit.hpp"
#include "io/scenario_toml.hpp"
#include "mpi/mpi_campaign.hpp"
#include "plot_options.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::cli {

namespace {

using nlohmann::ordered_json;

struct SweepOptions : OutputChoice {
    std::string file;
    std::vector<std::string> sets;
    std::string runs = "0";  ///< as given (parse_integer); 0: a single run per point
    std::string threads = "0";
    bool zip = false;  ///< the i-th values of every --set together instead of the grid
    RunChoice run;
};

/// The sweep as the options give it: its axes and every point's scenario, validated before the
/// first run (the first key varies slowest), and the output paths checked.
struct SweepPlan {
    io::SweepOptions sweep;
    std::vector<io::EditedPoint> points;
    long count = 0;
};

SweepPlan plan_sweep(const SweepOptions& o) {
    const Scenario base = io::load_scenario(o.file);  // the file itself, with its own messages
    (void)base;
    if (o.sets.empty()) throw io::InputError("sweep: at least one --set KEY=V1,V2,... is needed");
    SweepPlan plan;
    io::SweepOptions& w = plan.sweep;
    w.file = o.file;
    w.zip = o.zip;
    w.method = o.run.method;
    w.runs =
        parse_integer(o.runs, "sweep: --runs", 0, kMaxCampaignRuns, " (0 = one run per point)");
    w.threads =
        static_cast<int>(parse_integer(o.threads, "sweep: --threads", 0, 1024, " (0 = all cores)"));
    w.seed = parse_seed(o.run.seed, "sweep: --seed");
    w.axes = io::sweep_axes(o.sets);
    plan.count = io::edited_point_count(w.axes, o.zip, "sweep");
    const std::vector<std::string> inputs = {o.file};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"sweep.csv", "sweep.json"}, inputs);
    plan.points = io::edited_points(o.file, w.axes, o.zip, "sweep");
    return plan;
}

/// Single runs: the points dealt out to the ranks, then to the threads of each rank. On one
/// rank they stream into `doc` in point order; over ranks each rank's entries are gathered to
/// rank 0 as text (which then holds them all) and streamed there.
void sweep_single_runs(const SweepPlan& plan, io::Progress& bar, int& stop_signal,
                       io::SweepStream& doc) {
    std::vector<long> mine;
    for (long p = 0; p < plan.count; ++p)
        if (p % mpi::size() == mpi::rank()) mine.push_back(p);
    mpi::StopChannel channel;
    const long share = std::max<long>(1, static_cast<long>(mine.size()));
    const auto poll = [&](long done) {
        channel.poll();
        bar.update(done * plan.count / share);
    };
    const auto stop = [&] { return channel.stop_requested(); };
    if (mpi::size() == 1) {
        io::run_sweep_points(plan.points, mine, plan.sweep, poll, stop,
                             [&doc](long p, const ordered_json& j) { doc.add(p, j); });
        stop_signal = channel.finish();
        return;
    }
    const io::SweepEntries local = io::run_sweep_points(plan.points, mine, plan.sweep, poll, stop);
    stop_signal = channel.finish();
    for (const auto& [p, text] : mpi::gather_texts(local)) {  // sorted by point on rank 0
        if (p != doc.done()) break;                           // the longest finished prefix
        doc.add(p, ordered_json::parse(text));
    }
}

/// Campaigns: each point's campaign spread over the ranks, rank 0 streaming the entries.
void sweep_campaigns(const SweepPlan& plan, io::Progress& bar, int& stop_signal,
                     io::SweepStream& doc) {
    const io::SweepCampaignRunner run = [&](const Scenario& s, const CampaignOptions& co,
                                            const ProgressCallback& each, bool& stop_after) {
        int sig = 0;
        Campaign c = mpi::run_campaign(s, co, each, &sig);
        if (sig != 0) {
            stop_signal = sig;
            stop_after = true;
        }
        return c;
    };
    const auto progress = [&bar](long done, long) { bar.update(done); };
    const auto agree = [](bool stopped) { return mpi::broadcast_int(stopped ? 1 : 0) != 0; };
    io::run_sweep_campaigns(plan.points, plan.sweep, run, progress, agree, mpi::is_root(),
                            [&doc](long p, const ordered_json& j) { doc.add(p, j); });
}

void write_sweep_outputs(const SweepOptions& o, io::SweepStream& doc) {
    const auto csv = [&](std::ostream& os) { doc.write_csv(os); };
    const auto json = [&](std::ostream& os) { doc.write_json(os); };
    io::OutputTransaction out;  // every output of the command, or none
    out.forbid_inputs({o.file});
    if (!o.json.empty()) out.add(o.json, json);
    if (!o.csv.empty()) out.add(o.csv, csv);
    if (!o.plot.empty())
        io::plot_with_tool_styled(out, "plot_sweep.py", o.plot, "sweep.csv", csv, "sweep.json",
                                  json, {o.plot_style.format, io::scenario_title(o.file)});
    out.commit();
}

int run_sweep(const SweepOptions& o) {
    const SweepPlan plan = plan_sweep(o);
    const bool root_rank = mpi::is_root();
    if (!o.plot.empty() && root_rank) io::make_directory(o.plot);
    io::install_interrupt_handlers();
    const long runs = plan.sweep.runs;
    const bool campaign = runs > 0;
    io::Progress bar("sweep", campaign ? plan.count * runs : plan.count, "runs",
                     o.quiet || !root_rank);
    int stop_signal = 0;
    // the points' entries, their CSV rows and table lines in temporary files (issue 21, F3)
    io::SweepStream doc(plan.sweep, plan.points);
    if (campaign)
        sweep_campaigns(plan, bar, stop_signal, doc);
    else
        sweep_single_runs(plan, bar, stop_signal, doc);
    io::end_interruptible();  // from here a signal removes the outputs' temporary files and ends
    if (!root_rank) return mpi::broadcast_int(0);
    const long k = doc.done();
    const bool partial = k < plan.count;
    const int status = mpi::broadcast_int(partial ? 128 + (stop_signal != 0 ? stop_signal : 2) : 0);
    bar.finish(campaign ? k * runs : k, partial);
    if (!o.quiet && o.json != "-") doc.print_table(stdout);
    write_sweep_outputs(o, doc);
    return status;
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
    // under MPI an interrupted rank ends once its outputs are written (mpi::end_interrupted)
    const auto [sw, o] = add_command<SweepOptions>(
        app, action, "sweep",
        "parameter sweep: every combination of --set values, a run or a campaign each",
        [](const SweepOptions& c) { return mpi::end_interrupted(run_sweep(c)); });
    sw->add_option("FILE", o->file, "scenario file (TOML)")->required();
    sw->add_option("--set", o->sets,
                   "KEY=V1,V2,...: a scenario key as in the file (site.latitude_deg, "
                   "body.alpha0_arcmin[1] for one element) and its values; repeat for a grid")
        ->required();
    sw->add_option("--runs", o->runs,
                   "a Monte Carlo campaign of N runs per point (default: one run)");
    sw->add_option("--threads", o->threads, "worker threads per process (default 0 = all cores)");
    add_output_options(
        sw, *o,
        {"write the points as JSON ('-' = standard output)", "write one row per point as CSV",
         "draw the errors against the swept key(s) into this directory"});
    sw->add_flag("--zip", o->zip,
                 "pair the i-th values of every --set (as many in each) instead of every "
                 "combination");
    sw->add_flag("-q,--quiet", o->quiet, "do not print the table nor the progress");
    add_run_options(sw, o->run, true, false);
}

}  // namespace sinsalign::cli
