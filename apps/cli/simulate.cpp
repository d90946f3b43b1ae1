// `sinsalign simulate FILE`: the simulated sensors: the 20 Hz outputs of (9) and the 1 kHz pulse
// stream (docs/raw_log.md), with the file's random errors drawn from --seed.
#include <memory>
#include <string>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"

namespace sinsalign::cli {

namespace {

struct SimulateOptions {
    std::string file;
    std::string csv;
    std::string raw;
    std::string raw_format = "counts";
    RunChoice run;
};

int run_simulate(const SimulateOptions& o) {
    Scenario s = io::load_scenario(o.file);
    io::require_truth(s, o.file, "simulate");
    if (o.csv.empty() && o.raw.empty())
        throw io::InputError("simulate: give --csv OUT and/or --raw OUT");
    const RunOptions ro = run_options(o.run, s, !o.csv.empty());
    const io::LogFormat format = io::parse_log_format(o.raw_format);
    const std::vector<std::string> inputs = {o.file};
    io::check_output_paths({&o.raw, &o.csv}, inputs);
    AlignmentRun run;
    io::OutputTransaction out;  // both outputs or none; the raw stream's temp goes on a signal
    out.forbid_inputs(inputs);
    if (!o.raw.empty())  // the 1 kHz stream, written while it is simulated
        out.add(o.raw, [&](std::ostream& os) {
            io::LogWriter w(os, format, s, o.file);
            run = io::simulate_with_log(s, w, ro);
            if (!os) throw io::InputError(o.raw + ": write failed");
        });
    else
        run = simulate_alignment(s, ro);
    if (!o.csv.empty())
        out.add(o.csv, [&](std::ostream& os) { io::write_rates_csv(os, run.history); });
    out.commit();
    return 0;
}

}  // namespace

void add_simulate_command(CLI::App& app, Action& action) {
    const auto [simulate, o] = add_command<SimulateOptions>(
        app, action, "simulate", "simulate the sensor chain: 20 Hz outputs of (9)", run_simulate);
    simulate->add_option("FILE", o->file, "scenario file (TOML)")->required();
    simulate->add_option("--csv", o->csv, "CSV of the 20 Hz filtered outputs");
    simulate->add_option("--raw", o->raw,
                         "write the 1 kHz sensor stream, one row per T1 tick (docs/raw_log.md)");
    simulate
        ->add_option("--raw-format", o->raw_format,
                     "rows of --raw: counts (cumulative pulses, default) or increments "
                     "(rad, m/s per tick)")
        ->check(CLI::IsMember({"counts", "increments"}));
    add_run_options(simulate, o->run, false, true);
}

}  // namespace sinsalign::cli
