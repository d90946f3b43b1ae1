// `sinsalign compare FILE`: every registered method on the same simulated pulses, with the
// analytic limit and the information bound: a table, JSON, the errors against time as CSV and
// their figure (docs/methods.md).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "io/compare_report.hpp"
#include "io/errors.hpp"
#include "io/log_checks.hpp"
#include "io/output.hpp"
#include "io/paired_report.hpp"
#include "io/plot_style.hpp"
#include "io/report.hpp"
#include "io/scenario_edit.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"
#include "plot_options.hpp"
#include "sinsalign/estimator/methods/registry.hpp"

namespace sinsalign::cli {

namespace {

using nlohmann::ordered_json;

struct CompareOptions : OutputChoice {
    std::string file;
    RunChoice run;
    // paired Monte Carlo (issue 24): --runs N, and points of --set KEY=V1,... (grid or --zip)
    std::string runs;     ///< "" = a single run
    std::string threads;  ///< "" = 0: all cores
    std::vector<std::string> sets;
    bool zip = false;
    // a recorded log (issue 20): every method on its readings
    LogDataChoice log;
    LogWindowChoice window;
};

/// The refusals of compare --data: the options that simulate.
void check_compare_log_options(const CompareOptions& o) {
    if (!o.runs.empty() || !o.sets.empty() || o.zip || !o.threads.empty())
        throw io::InputError(
            "compare: --runs, --set, --zip and --threads simulate; drop them with --data");
    if (!o.csv.empty() || !o.plot.empty())
        throw io::InputError(
            "compare: --csv and --plot draw simulated errors against time; with --data use align "
            "--data LOG --method M --csv/--plot for each method");
    if (!o.run.run.empty())
        throw io::InputError("compare: --run K replays a Monte Carlo run; drop it with --data");
}

/// The table of compare --data: the analytic solution's attitude and each method's.
void print_compare_log(const CompareOptions& o, const ordered_json& doc, const io::LogReport& log) {
    std::cout << "every method on " << o.log.data
              << " (no truth: each against the analytic solution "
              << "of the record's means)\n";
    io::print_log_window(std::cout, log.window);
    const auto line = [](const std::string& name, const ordered_json& part) {
        const ordered_json& e = part["euler_ned_deg"];
        char buf[200];
        std::snprintf(buf, sizeof buf, "%-12s heading %12.6f  pitch %10.6f  roll %11.6f deg\n",
                      name.c_str(), e["yaw"].get<double>(), e["pitch"].get<double>(),
                      e["roll"].get<double>());
        std::cout << buf;
    };
    line("analytic", doc["analytic"]);
    for (const auto& [name, part] : doc["methods"].items()) line(name, part);
}

/// compare CONFIG --data LOG: every method on the log's readings (each reads the log once), the
/// analytic solution of the record's means, each method's attitude beside it; the JSON as for a
/// simulation without truth: methods.<name> holds that method's `filter` part of `align --data`.
int run_compare_log(const CompareOptions& o) {
    check_compare_log_options(o);
    Scenario s = io::load_scenario(o.file);
    const std::vector<std::string> inputs = {o.file, o.log.data};
    io::check_output_paths({&o.json}, inputs);
    io::LogOptions lo = log_options(o.log);
    apply_window(o.window, "compare", lo);
    ordered_json doc;
    ordered_json methods = ordered_json::object();
    io::LogReport log;
    for (const std::string& m : method_names()) {
        RunOptions ro = run_options(o.run, s, false);
        ro.method = m;
        ro.measure_noise = true;  // the σ of every method (filter.sigma)
        const AlignmentRun run = io::align_from_log(s, o.log.data, lo, ro, &log);
        Scenario record = s;
        record.timing = log.timing;
        auto j = io::alignment_json(record, run, true);
        if (doc.is_null()) {
            doc = j;
            doc.erase("filter");
            doc["method"] = "compare";
            doc["scenario_file"] = o.file;
            doc["data_file"] = o.log.data;
            doc["log_window"] = io::log_window_json(log.window);
            doc["log_checks"] = io::log_checks_json(record, log);
            print_log_warnings(log);
        }
        methods[m] = j["filter"];
    }
    doc["methods"] = methods;
    if (!o.quiet && o.json != "-") print_compare_log(o, doc, log);
    io::OutputTransaction out;
    out.forbid_inputs(inputs);
    if (!o.json.empty()) out.add(o.json, [&](std::ostream& os) { os << doc.dump(2) << '\n'; });
    out.commit();
    return 0;
}

int run_paired(const CompareOptions& o) {
    const long runs =
        parse_integer(o.runs, "compare: --runs", 2, kMaxCampaignRuns, " (a spread needs two runs)");
    const int threads =
        static_cast<int>(o.threads.empty() ? 0
                                           : parse_integer(o.threads, "compare: --threads", 0, 1024,
                                                           " (0 = all cores)"));
    if (!o.run.run.empty())
        throw io::InputError("compare: --run K replays one run; drop it with --runs");
    const Scenario base = io::load_scenario(o.file);
    io::require_truth(base, o.file, "be compared over Monte Carlo runs (compare --runs)");
    const std::uint64_t seed = parse_seed(o.run.seed, "compare: --seed");
    std::vector<io::EditAxis> axes;
    for (const std::string& spec : o.sets) axes.push_back(io::parse_edit_axis(spec, "compare"));
    const std::vector<std::string> inputs = {o.file};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"compare_runs.csv", "compare_runs.json"}, inputs);
    std::vector<io::EditedPoint> edited;
    if (axes.empty()) {
        edited.resize(1);
        edited[0].scenario = base;
    } else {
        edited = io::edited_points(o.file, axes, o.zip, "compare");
    }
    std::vector<io::PairedPoint> points;
    for (const io::EditedPoint& p : edited)
        points.push_back(io::run_paired_point(p, method_names(), runs, seed, threads));
    if (!o.quiet && o.json != "-") io::print_paired_table(std::cout, points, runs, seed);
    const auto json = [&](std::ostream& os) {
        auto j = io::paired_json(points, axes, runs, seed);
        j["scenario_file"] = o.file;
        os << j.dump(2) << '\n';
    };
    const auto csv = [&](std::ostream& os) { io::write_paired_csv(os, points, axes); };
    io::OutputTransaction out;  // every output of the command, or none
    if (!o.json.empty()) out.add(o.json, json);
    if (!o.csv.empty()) out.add(o.csv, csv);
    if (!o.plot.empty())
        io::plot_with_tool_styled(out, "plot_compare_runs.py", o.plot, "compare_runs.csv", csv,
                                  "compare_runs.json", json,
                                  {o.plot_style.format, io::scenario_title(o.file)});
    out.commit();
    return 0;
}

int run_compare(const CompareOptions& o) {
    if (!o.log.data.empty()) return run_compare_log(o);
    if (o.log.force || o.window.any())
        throw io::InputError(
            "compare: --force, --from, --to and --window apply to a log; give --data LOG");
    if (!o.runs.empty()) return run_paired(o);
    if (!o.sets.empty() || o.zip || !o.threads.empty())
        throw io::InputError("compare: --set, --zip and --threads apply to --runs N");
    Scenario s = io::load_scenario(o.file);
    if (!s.has_truth)
        throw io::InputError(
            o.file +
            ": compare needs a simulation scenario (a [body] and the "
            "sensor errors); this file is a configuration only: compare the methods on a "
            "log with --data LOG");
    const std::vector<std::string> inputs = {o.file};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"compare.csv", "compare.json"}, inputs);
    const bool want_history = !o.csv.empty() || !o.plot.empty();
    RunOptions ro = run_options(o.run, s, want_history);
    ro.measure_noise = true;  // the σ of every method (filter.sigma)
    const ComparisonRun c = compare_methods(s, method_names(), ro);
    if (!o.quiet && o.json != "-") io::print_comparison(std::cout, s, c);
    const auto json = [&]() {
        auto j = io::comparison_json(s, c);
        j["scenario_file"] = o.file;
        return j;
    };
    io::OutputTransaction out;  // every output of the command, or none
    out.forbid_inputs(inputs);
    if (!o.json.empty()) out.add(o.json, [&](std::ostream& os) { os << json().dump(2) << '\n'; });
    if (!o.csv.empty())
        out.add(o.csv, [&](std::ostream& os) { io::write_comparison_csv(os, s, c); });
    if (!o.plot.empty())
        io::plot_with_tool_styled(
            out, "plot_compare.py", o.plot, "compare.csv",
            [&](std::ostream& os) { io::write_comparison_csv(os, s, c); }, "compare.json",
            [&](std::ostream& os) { os << json().dump(2) << '\n'; },
            {o.plot_style.format, io::scenario_title(o.file)});
    out.commit();
    return 0;
}

}  // namespace

void add_compare_command(CLI::App& app, Action& action) {
    const auto [cmp, o] = add_command<CompareOptions>(
        app, action, "compare",
        "every alignment method on the same pulses, with the analytic limit and the "
        "information bound",
        run_compare);
    cmp->add_option("FILE", o->file, "scenario file (TOML)")->required();
    add_output_options(cmp, *o,
                       {"write methods.<name>, the limit and the bound as JSON",
                        "write every method's error against time (20 Hz) as CSV",
                        "draw the errors against time into this directory"});
    cmp->add_flag("-q,--quiet", o->quiet, "do not print the table");
    cmp->add_option("--runs", o->runs,
                    "paired Monte Carlo: every method on the same N runs (the [dispersion] "
                    "spreads and random errors); heading, pitch, roll spreads with 95 % intervals "
                    "and the paired differences");
    cmp->add_option("--threads", o->threads, "with --runs: worker threads (default 0 = all cores)");
    cmp->add_option("--set", o->sets,
                    "with --runs: KEY=V1,V2,...: a scenario key and its values, a comparison at "
                    "each (timing.duration_s moves timing.average_from_s with it); repeat for a "
                    "grid");
    cmp->add_flag("--zip", o->zip, "with --set: pair the i-th values instead of the grid");
    add_data_options(cmp, o->log,
                     {"every method on the readings of this log instead of a simulation (a "
                      "configuration without truth; docs/raw_log.md)",
                      "format of --data: auto, counts, increments, imu-text or psins",
                      "with --data: align the log even when its metadata or physics disagree "
                      "with the configuration (warnings instead of refusals)"});
    add_window_options(cmp, o->window);
    add_run_options(cmp, o->run, false, true);
}

}  // namespace sinsalign::cli
