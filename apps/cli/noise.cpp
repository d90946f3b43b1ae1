// `sinsalign noise LOG [--config FILE] [--data-format F] [--from S] [--to S] [--json OUT]
// [--csv OUT] [--plot DIR] [--plot-format F] [-q]` (issue 24): the overlapping Allan deviation of
// every channel of a static record and the fitted noise terms (docs/noise.md).
#include <iostream>
#include <limits>
#include <memory>
#include <string>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/noise_report.hpp"
#include "io/output.hpp"
#include "io/plot_style.hpp"
#include "plot_options.hpp"

namespace sinsalign::cli {

namespace {

struct NoiseOptions : OutputChoice {
    std::string log, config;
    std::string data_format = "auto";
    double from_s = 0.0;
    double to_s = std::numeric_limits<double>::infinity();
    std::string window;  ///< "auto" or empty
};

int run_noise(const NoiseOptions& o) {
    const std::vector<std::string> inputs = {o.log, o.config};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"allan.csv", "noise.json"}, inputs);
    io::NoiseInput in;
    in.log = o.log;
    in.config = o.config;
    in.format = io::parse_log_format(o.data_format);
    in.from_s = o.from_s;
    in.to_s = o.to_s;
    in.auto_window = o.window == "auto";
    const io::NoiseReport r = io::measure_noise(in);
    for (const std::string& w : r.warnings) std::cerr << "sinsalign: warning: " << w << '\n';
    if (!o.quiet && o.json != "-") io::print_noise_table(std::cout, r);
    const auto json = [&r](std::ostream& os) { os << io::noise_json(r).dump(2) << '\n'; };
    const auto csv = [&r](std::ostream& os) { io::write_noise_csv(os, r); };
    io::OutputTransaction out;  // every output of the command, or none
    out.forbid_inputs(inputs);
    if (!o.json.empty()) out.add(o.json, json);
    if (!o.csv.empty()) out.add(o.csv, csv);
    if (!o.plot.empty()) {
        io::PlotStyle style = o.plot_style;
        style.title = io::scenario_title(o.log);
        io::plot_with_tool_styled(out, "plot_noise.py", o.plot, "allan.csv", csv, "noise.json",
                                  json, style);
    }
    out.commit();
    return 0;
}

}  // namespace

void add_noise_command(CLI::App& app, Action& action) {
    const auto [cmd, o] = add_command<NoiseOptions>(
        app, action, "noise",
        "Allan deviation of a static log and its noise: ARW, bias instability, VRW, random walks",
        run_noise);
    cmd->add_option("LOG", o->log, "static sensor log ('-' = standard input)")->required();
    cmd->add_option("--config", o->config,
                    "scenario or configuration: the sampling period timing.t1_s, the pulse "
                    "weights, [imu] (default: the log's '# t1_s', '# gyro_pulse_rad', "
                    "'# accel_pulse_mps' lines)");
    cmd->add_option("--data-format", o->data_format,
                    "format of LOG: auto (from the header), counts, increments or imu-text")
        ->check(CLI::IsMember({"auto", "counts", "increments", "imu-text"}));
    cmd->add_option("--from", o->from_s, "start of the window, s after the record's start");
    cmd->add_option("--to", o->to_s, "end of the window, s after the record's start");
    cmd->add_option("--window", o->window,
                    "auto: the window is the longest static stretch (at least 120 s free of "
                    "refused motion, as align --window auto finds it; needs --config), inside "
                    "--from/--to when given")
        ->check(CLI::IsMember({"auto"}));
    add_output_options(
        cmd, *o,
        {"write the fit, the curves and the [kalman] assumptions as JSON ('-' = "
         "standard output)",
         "write the Allan deviations and the fitted curves as CSV",
         "draw the log-log Allan deviation with the fitted terms into this directory"});
    cmd->add_flag("-q,--quiet", o->quiet, "do not print the table");
}

}  // namespace sinsalign::cli
