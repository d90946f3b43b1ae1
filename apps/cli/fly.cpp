// `sinsalign fly FILE [--json OUT] [--csv OUT] [--plot DIR] [-q]`: aligns on the scenario
// (simulate_alignment), flies its [flight] from the end of the alignment and reports the errors
// (docs/navigation.md). Registered from main.cpp by add_fly_command; the action it stores runs
// inside main's error handling (InputError, std::invalid_argument -> exit 2).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/flight_report.hpp"
#include "io/output.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"
#include "plot_options.hpp"
#include "sinsalign/sim/flight.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::cli {

namespace {

struct FlyOptions : OutputChoice {
    std::string file;
    LogDataChoice log;  ///< --data: the raw sensor log of the alignment (docs/raw_log.md)
    RunChoice run;
};

constexpr double kHistoryPeriodS = 0.1;  // 10 Hz

int run_fly(const FlyOptions& o) {
    Scenario s = io::load_scenario(o.file);
    io::require_truth(s, o.file, "fly (the flight's sensors are simulated from the truth)");
    if (!s.flight.present)
        throw io::InputError(o.file + ": no [flight] table; `fly` needs one (docs/scenario.md)");
    const std::vector<std::string> inputs = {o.file, o.log.data};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"flight.csv", "flight.json"}, inputs);
    // the alignment from the logged stream when given; the flight's sensors are simulated
    const RunOptions ro = run_options(o.run, s, false);
    if (o.log.force && o.log.data.empty())
        throw io::InputError("fly: --force applies to a log; give --data LOG");
    AlignmentRun run;
    if (o.log.data.empty()) {
        run = simulate_alignment(s, ro);
    } else {
        io::LogReport log;
        run = io::align_from_log(s, o.log.data, log_options(o.log), ro, &log);
        print_log_warnings(log);
    }
    std::vector<FlightSample> history;
    const bool want_history = !o.csv.empty() || !o.plot.empty();
    const Rng flight_noise = flight_stream(ro.seed, ro.run_index);
    const FlightResult f =
        simulate_flight(s, run, want_history ? &history : nullptr, kHistoryPeriodS, &flight_noise);
    if (!o.quiet && o.json != "-" && o.csv != "-") io::print_flight_summary(std::cout, f);
    io::OutputTransaction out;  // every output of the command, or none
    out.forbid_inputs(inputs);
    if (!o.json.empty()) {
        auto j = io::flight_json(s, run, f);
        j["scenario_file"] = o.file;
        out.add(o.json, [j](std::ostream& os) { os << j.dump(2) << '\n'; });
    }
    if (!o.csv.empty())
        out.add(o.csv, [&](std::ostream& os) { io::write_flight_csv(os, history); });
    if (!o.plot.empty())
        io::plot_with_tool_styled(
            out, "plot_flight.py", o.plot, "flight.csv",
            [&](std::ostream& os) { io::write_flight_csv(os, history); }, "flight.json",
            [&](std::ostream& os) {
                auto j = io::flight_json(s, run, f);
                j["scenario_file"] = o.file;
                os << j.dump(2) << '\n';
            },
            {o.plot_style.format, io::scenario_title(o.file)});
    out.commit();
    return 0;
}

}  // namespace

/// Adds the `fly` subcommand to `app`; when it is given on the command line, `action` is set to
/// the function that runs it (main calls it inside its error handling).
void add_fly_command(CLI::App& app, std::function<int()>& action) {
    const auto [fly, o] = add_command<FlyOptions>(
        app, action, "fly",
        "align, then fly the scenario's [flight] with the result: navigation errors", run_fly);
    fly->add_option("FILE", o->file, "scenario file (TOML) with a [flight] table")->required();
    add_output_options(fly, *o,
                       {"write the alignment and flight results as JSON ('-' = standard output)",
                        "write the 10 Hz error history of the flight as CSV",
                        "draw the error growth into this directory"});
    add_data_options(
        fly, o->log,
        {"align on the sensor readings of this raw log (docs/raw_log.md); the flight is "
         "simulated",
         "format of --data: counts, increments, auto (from the header), imu-text or psins",
         "fly from --data LOG even when its metadata or physics disagree with the scenario: "
         "warnings instead of refusals"});
    fly->add_flag("-q,--quiet", o->quiet, "do not print the summary");
    add_run_options(fly, o->run, true, true);
}

}  // namespace sinsalign::cli
