// `sinsalign sweep FILE --set KEY=V1,V2,... [--set KEY2=...] [--runs N] [--seed S] [--method M]
// [--threads K] [--json OUT] [--csv OUT] [--plot DIR] [-q]` (issue 15): the grid of every
// combination of the values; each point is the single run of the file with those values (what
// `align FILE --seed S` gives on the edited file), or a Monte Carlo campaign with --runs N.
// A KEY is a scenario key as in the TOML file ("site.latitude_deg", "body.alpha0_arcmin[1]" for
// one element of a vector key): the file's TOML table is edited and re-parsed by parse_scenario,
// so every point is validated with the reader's messages, all before the first run.
// Under MPI (mpi_campaign.hpp) single-run points are dealt out to the ranks and a point's
// campaign is spread over them; rank 0 writes. docs/montecarlo.md.
#include <toml++/toml.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/interrupt.hpp"
#include "io/montecarlo_report.hpp"
#include "io/output.hpp"
#include "io/progress.hpp"
#include "io/report.hpp"
#include "io/scenario_edit.hpp"
#include "io/scenario_toml.hpp"
#include "mpi/mpi_campaign.hpp"
#include "plot_options.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::cli {

namespace {

using nlohmann::ordered_json;

struct SweepOptions {
    std::string file;
    std::vector<std::string> sets;
    std::string runs = "0";  ///< as given (parse_integer); 0: a single run per point
    std::string threads = "0";
    std::string json, csv, plot;
    io::PlotStyle plot_style;
    bool quiet = false;
    bool zip = false;  ///< the i-th values of every --set together instead of the grid
    RunChoice run;
};

using Axis = io::EditAxis;
using Point = io::EditedPoint;

ordered_json errors_json(const McErrors& e) {
    ordered_json j;
    for (int i = 0; i < kMcErrorCount; ++i) j[io::kMcErrorNames[i]] = e[i] * io::mc_error_unit(i);
    return j;
}

/// One row per point: the swept values, then per error the filter's error (single runs) or
/// the filter's mean and std (campaigns).
void write_sweep_csv(std::ostream& os, const std::vector<Axis>& axes, const ordered_json& points,
                     bool campaign) {
    os << "point";
    for (const Axis& a : axes) os << ',' << a.name;
    for (const char* n : io::kMcErrorNames) {
        if (campaign)
            os << ',' << n << "_mean," << n << "_std";
        else
            os << ',' << n << ",analytic_" << n;
    }
    os << '\n';
    char buf[40];
    const auto put = [&](const ordered_json& v) {
        if (v.is_number()) {
            std::snprintf(buf, sizeof buf, ",%.17g", v.get<double>());
            os << buf;
        } else {
            os << ',' << (v.is_string() ? v.get<std::string>() : v.dump());
        }
    };
    for (const auto& p : points) {
        os << p["point"].get<long>();
        for (const Axis& a : axes) put(p["set"][a.name]);
        for (const char* n : io::kMcErrorNames) {
            if (campaign) {
                put(p["errors"][n]["mean"]);
                put(p["errors"][n]["std"]);
            } else {
                put(p["filter_errors"][n]);
                put(p["analytic_errors"][n]);
            }
        }
        os << '\n';
    }
}

int run_sweep(const SweepOptions& o) {
    const Scenario base = io::load_scenario(o.file);  // the file itself, with its own messages
    (void)base;
    if (o.sets.empty()) throw io::InputError("sweep: at least one --set KEY=V1,V2,... is needed");
    const long runs =
        parse_integer(o.runs, "sweep: --runs", 0, kMaxCampaignRuns, " (0 = one run per point)");
    const int threads =
        static_cast<int>(parse_integer(o.threads, "sweep: --threads", 0, 1024, " (0 = all cores)"));
    const std::uint64_t seed = parse_seed(o.run.seed, "sweep: --seed");
    std::vector<Axis> axes;
    for (const auto& spec : o.sets) {
        axes.push_back(io::parse_edit_axis(spec, "sweep"));
        for (std::size_t i = 0; i + 1 < axes.size(); ++i)
            if (axes[i].name == axes.back().name)
                throw io::InputError("sweep: --set " + axes.back().name + " given twice");
    }
    const long count = io::edited_point_count(axes, o.zip, "sweep");
    const std::vector<std::string> inputs = {o.file};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"sweep.csv", "sweep.json"}, inputs);
    // Every point's scenario, validated before the first run (the first key varies slowest).
    const std::vector<Point> points = io::edited_points(o.file, axes, o.zip, "sweep");

    const bool root_rank = mpi::is_root();
    if (!o.plot.empty() && root_rank) io::make_directory(o.plot);
    io::install_interrupt_handlers();
    const bool campaign = runs > 0;
    io::Progress bar("sweep", campaign ? count * runs : count, "runs", o.quiet || !root_rank);

    std::vector<std::pair<long, std::string>> local;  // (point, its JSON) computed here
    int stop_signal = 0;
    bool stopped = false;
    if (!campaign) {
        // single runs: points dealt out to the ranks, then to the threads of each rank
        std::vector<long> mine;
        for (long p = 0; p < count; ++p)
            if (p % mpi::size() == mpi::rank()) mine.push_back(p);
        int threads = threads > 0
                          ? threads
                          : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
        threads =
            static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(threads, mine.size())));
        mpi::StopChannel channel;
        std::atomic<std::size_t> next{0};
        std::atomic<long> done{0};
        std::mutex mutex;
        std::exception_ptr error;
        const auto worker = [&] {
            for (;;) {
                if (channel.stop_requested()) break;
                const std::size_t k = next.fetch_add(1);
                if (k >= mine.size()) break;
                const long p = mine[k];
                try {
                    const Point& pt = points[static_cast<std::size_t>(p)];
                    RunOptions ro;
                    ro.method = o.run.method;
                    ro.seed = seed;
                    const AlignmentRun run = simulate_alignment(pt.scenario, ro);
                    ordered_json j;
                    j["point"] = p;
                    j["set"] = pt.set;
                    if (!pt.moved.empty()) j["moved"] = pt.moved;
                    if (!pt.moved.empty()) j["moved"] = pt.moved;
                    const ordered_json result = io::alignment_json(pt.scenario, run, true);
                    for (const auto& [key, value] : result.items()) j[key] = value;
                    j["filter_errors"] =
                        errors_json(filter_errors(run.filter, run.truth, pt.scenario.alpha0_rad));
                    j["analytic_errors"] = errors_json(
                        analytic_errors(run.analytic, run.truth, pt.scenario.alpha0_rad));
                    std::lock_guard<std::mutex> lock(mutex);
                    local.emplace_back(p, j.dump());
                } catch (...) {
                    std::lock_guard<std::mutex> lock(mutex);
                    if (!error) error = std::current_exception();
                }
                done.fetch_add(1);
            }
        };
        std::atomic<int> alive{threads};
        const auto run_worker = [&] {
            worker();
            alive.fetch_sub(1);
        };
        std::vector<std::thread> pool;
        for (int t = 0; t < threads; ++t) pool.emplace_back(run_worker);
        while (alive.load() > 0) {  // the workers stop after their point once a signal is seen
            channel.poll();
            bar.update(done.load() * count / std::max<long>(1, static_cast<long>(mine.size())));
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        for (auto& th : pool) th.join();
        if (error) std::rethrow_exception(error);
        stop_signal = channel.finish();
    } else {
        for (long p = 0; p < count && !stopped; ++p) {
            const Point& pt = points[static_cast<std::size_t>(p)];
            CampaignOptions co;
            co.runs = runs;
            co.seed = seed;
            co.threads = threads;
            co.method = o.run.method;
            const ProgressCallback progress = [&bar, p, runs = runs](long d, long total) {
                bar.update(p * runs + (total > 0 ? d * runs / total : d));
            };
            int sig = 0;
            const Campaign c = mpi::run_campaign(pt.scenario, co, progress, &sig);
            if (sig != 0) {
                stop_signal = sig;
                stopped = true;
            }
            if (root_rank && !c.partial) {
                ordered_json j;
                j["point"] = p;
                j["set"] = pt.set;
                if (!pt.moved.empty()) j["moved"] = pt.moved;
                const ordered_json result = io::montecarlo_json(pt.scenario, c);
                for (const auto& [key, value] : result.items()) j[key] = value;
                local.emplace_back(p, j.dump());
            }
            if (c.partial) stopped = true;
            stopped = mpi::broadcast_int(stopped ? 1 : 0) != 0;
        }
    }
    io::end_interruptible();  // from here a signal removes the outputs' temporary files and ends
    const auto gathered = campaign ? mpi::gather_texts(root_rank ? local : decltype(local){})
                                   : mpi::gather_texts(local);
    if (!root_rank) return mpi::broadcast_int(0);

    ordered_json list = ordered_json::array();
    long k = 0;  // the longest prefix of finished points
    for (const auto& [p, js] : gathered) {
        if (p != k) break;
        list.push_back(ordered_json::parse(js));
        ++k;
    }
    const bool partial = k < count;
    const int status = mpi::broadcast_int(partial ? 128 + (stop_signal != 0 ? stop_signal : 2) : 0);
    bar.finish(campaign ? k * runs : k, partial);

    ordered_json doc;
    doc["scenario_file"] = o.file;
    doc["method"] = o.run.method;
    doc["seed"] = seed;
    if (campaign) doc["runs"] = runs;
    ordered_json keys = ordered_json::array(), values = ordered_json::object();
    for (const Axis& a : axes) {
        keys.push_back(a.name);
        ordered_json vs = ordered_json::array();
        for (std::size_t i = 0; i < a.texts.size(); ++i) {
            long p = static_cast<long>(i), stride = 1;  // the first point with value i of a
            if (!o.zip)
                for (std::size_t m = axes.size(); m-- > 0;) {
                    if (&axes[m] == &a) p = static_cast<long>(i) * stride;
                    stride *= static_cast<long>(axes[m].texts.size());
                }
            vs.push_back(points[static_cast<std::size_t>(p)].set[a.name]);
        }
        values[a.name] = vs;
    }
    doc["keys"] = keys;
    if (o.zip) doc["zip"] = true;
    doc["values"] = values;
    doc["points_total"] = count;
    if (partial) {
        doc["partial"] = true;
        doc["points_done"] = k;
    }
    doc["points"] = list;

    if (!o.quiet && o.json != "-") {
        std::printf("sweep: %ld of %ld points%s (%s)\n", k, count, partial ? " [interrupted]" : "",
                    campaign ? ("Monte Carlo, " + std::to_string(runs) + " runs each").c_str()
                             : "single runs");
        for (const auto& p : list) {
            std::printf("  %s:", p["set"].dump().c_str());
            const auto& e = campaign ? p["errors"] : p["filter_errors"];
            for (const char* n : {"alpha_x_arcmin", "alpha_y_arcmin", "alpha_z_arcmin"}) {
                const double v = campaign ? e[n]["std"].get<double>() : e[n].get<double>();
                std::printf(" %s%s %.5g", n, campaign ? " std" : "", v);
            }
            std::printf("\n");
        }
    }
    const auto csv = [&](std::ostream& os) { write_sweep_csv(os, axes, list, campaign); };
    const auto json = [&](std::ostream& os) { os << doc.dump(2) << '\n'; };
    io::OutputTransaction out;  // every output of the command, or none
    out.forbid_inputs(inputs);
    if (!o.json.empty()) out.add(o.json, json);
    if (!o.csv.empty()) out.add(o.csv, csv);
    if (!o.plot.empty())
        io::plot_with_tool_styled(out, "plot_sweep.py", o.plot, "sweep.csv", csv, "sweep.json",
                                  json, {o.plot_style.format, io::scenario_title(o.file)});
    out.commit();
    return status;
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
    auto o = std::make_shared<SweepOptions>();
    auto* sw = app.add_subcommand(
        "sweep", "parameter sweep: every combination of --set values, a run or a campaign each");
    sw->add_option("FILE", o->file, "scenario file (TOML)")->required();
    sw->add_option("--set", o->sets,
                   "KEY=V1,V2,...: a scenario key as in the file (site.latitude_deg, "
                   "body.alpha0_arcmin[1] for one element) and its values; repeat for a grid")
        ->required();
    sw->add_option("--runs", o->runs,
                   "a Monte Carlo campaign of N runs per point (default: one run)");
    sw->add_option("--threads", o->threads, "worker threads per process (default 0 = all cores)");
    sw->add_option("--json", o->json, "write the points as JSON ('-' = standard output)");
    sw->add_option("--csv", o->csv, "write one row per point as CSV");
    sw->add_option("--plot", o->plot,
                   "draw the errors against the swept key(s) into this directory");
    add_plot_format_option(sw, o->plot_style);
    sw->add_flag("--zip", o->zip,
                 "pair the i-th values of every --set (as many in each) instead of every "
                 "combination");
    sw->add_flag("-q,--quiet", o->quiet, "do not print the table nor the progress");
    add_run_options(sw, o->run, true, false);
    sw->callback([o, &action] { action = [o] { return run_sweep(*o); }; });
}

}  // namespace sinsalign::cli
