// `sinsalign align FILE`: one alignment, simulated or on a recorded log (--data), with the
// chosen method; the seed's table, JSON, the 20 Hz history and its plots.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/log_checks.hpp"
#include "io/output.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"
#include "plot_options.hpp"

namespace sinsalign::cli {

namespace {

struct AlignOptions : OutputChoice {
    std::string file;
    LogDataChoice log;  ///< --data: the raw sensor log to align on (docs/raw_log.md)
    bool static_only = false;
    LogWindowChoice window;
    RunChoice run;
};

/// The combinations align refuses: --static with --data; a simulation without truth; --force,
/// --from, --to, --window without --data.
void check_align_options(const AlignOptions& o, const Scenario& s) {
    if (o.static_only && !o.log.data.empty())
        throw io::InputError("align: --data LOG needs the time-domain run; drop --static");
    if (o.log.data.empty()) io::require_truth(s, o.file, "be simulated (align without --data)");
    if (o.log.force && o.log.data.empty())
        throw io::InputError("align: --force applies to a log; give --data LOG");
    if (o.log.data.empty() && o.window.any())
        throw io::InputError(
            "align: --from, --to and --window choose rows of a log; give --data LOG");
}

/// --json, --csv and --plot: every output, or none.
void write_align_outputs(const AlignOptions& o, const Scenario& s, const AlignmentRun& run,
                         const io::LogReport& log, bool with_filter) {
    io::OutputTransaction out;  // every output of the command, or none
    out.forbid_inputs({o.file, o.log.data});
    if (!o.json.empty()) {
        auto j = io::alignment_json(s, run, with_filter);
        j["scenario_file"] = o.file;
        if (!o.log.data.empty()) {
            j["data_file"] = o.log.data;
            j["log_window"] = io::log_window_json(log.window);
            j["log_checks"] = io::log_checks_json(s, log);
        }
        out.add(o.json, [j](std::ostream& os) { os << j.dump(2) << '\n'; });
    }
    if (!o.csv.empty())
        out.add(o.csv, [&](std::ostream& os) { io::write_history_csv(os, run.history); });
    if (!o.plot.empty())
        io::plot_with_tool_styled(
            out, "plot_convergence.py", o.plot, "history.csv",
            [&](std::ostream& os) { io::write_history_csv(os, run.history); }, "result.json",
            [&](std::ostream& os) {
                os << io::alignment_json(s, run, with_filter).dump(2) << '\n';
            },
            {o.plot_style.format, io::scenario_title(o.file)});
    out.commit();
}

int run_align(const AlignOptions& o) {
    Scenario s = io::load_scenario(o.file);
    const std::vector<std::string> inputs = {o.file, o.log.data};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"history.csv", "result.json"}, inputs);
    check_align_options(o, s);
    const bool want_history = !o.csv.empty() || !o.plot.empty();
    RunOptions ro = run_options(o.run, s, want_history);
    ro.measure_noise = !o.quiet || !o.json.empty();  // for filter.sigma, wherever it is shown
    AlignmentRun run;
    io::LogReport log;
    const auto t0 = std::chrono::steady_clock::now();
    if (o.static_only) {
        run = static_run(s);
    } else if (!o.log.data.empty()) {
        io::LogOptions lo = log_options(o.log);
        apply_window(o.window, "align", lo);
        run = io::align_from_log(s, o.log.data, lo, ro, &log);
        s.timing = log.timing;  // the record's (a configuration may take it from the log)
        print_log_warnings(log);
    } else {
        run = simulate_alignment(s, ro);
    }
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool with_filter = !o.static_only;
    if (!o.quiet && o.json != "-") {
        io::print_table(std::cout, s, run, with_filter);
        if (with_filter)
            std::cout << "time-domain run: " << s.timing.ticks_t1() << " ticks of T1"
                      << (o.log.data.empty() ? "" : " from " + o.log.data) << " in " << elapsed
                      << " s\n";
        if (!o.log.data.empty()) io::print_log_window(std::cout, log.window);
    }
    write_align_outputs(o, s, run, log, with_filter);
    return 0;
}

}  // namespace

void add_align_command(CLI::App& app, Action& action) {
    const auto [align, o] = add_command<AlignOptions>(
        app, action, "align", "align on a scenario: the seed's table, JSON, history", run_align);
    align->add_option("FILE", o->file, "scenario file (TOML)")->required();
    add_output_options(align, *o,
                       {"write the results as JSON ('-' = standard output)",
                        "write the 20 Hz history of every estimate as CSV",
                        "draw convergence plots into this directory"});
    add_data_options(
        align, o->log,
        {"align on the sensor readings of this raw log instead of simulating them "
         "(docs/raw_log.md; '-' = standard input)",
         "format of --data: counts, increments or auto (from the header), or "
         "imu-text (rows 'time dtheta dv' of a foreign IMU, axes by [imu]), or psins (the "
         "PSINS toolbox's .imu: header rows and integer counts)",
         "align --data LOG even when its metadata or its physics disagree with the "
         "configuration (not a static pad at the site): warnings instead of refusals"});
    add_window_options(align, o->window);
    align->add_flag("--static", o->static_only, "only the static model and the analytic solution");
    align->add_flag("-q,--quiet", o->quiet, "do not print the table");
    add_run_options(align, o->run, true, true);
}

}  // namespace sinsalign::cli
