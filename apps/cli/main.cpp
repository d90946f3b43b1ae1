// sinsalign: the command-line simulator. A thin client: argument parsing, files, printing.
// Everything it computes comes from the core library. Exit status: 0 success, 2 bad input
// (one-line message on standard error, no output file written), 1 internal error.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <string>

#include "io/cli_errors.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "io/sensor_log.hpp"
#include "sinsalign/alignment.hpp"
#include "sinsalign/filters.hpp"

using namespace sinsalign;

void add_fly_command(CLI::App& app, std::function<int()>& action);         // apps/cli/fly.cpp
void add_montecarlo_command(CLI::App& app, std::function<int()>& action);  // apps/cli/montecarlo.cpp

namespace {

struct AlignOptions {
    std::string file;
    std::string json;
    std::string csv;
    std::string plot;
    std::string data;                 ///< raw sensor log to align on (docs/raw_log.md)
    std::string data_format = "auto";
    bool static_only = false;
    bool quiet = false;
};

int run_align(const AlignOptions& o) {
    const Scenario s = io::load_scenario(o.file);
    io::check_output_paths({&o.json, &o.csv});
    if (o.static_only && !o.data.empty())
        throw io::InputError("align: --data LOG needs the time-domain run; drop --static");
    std::vector<HistoryRow> history;
    const bool want_history = !o.csv.empty() || !o.plot.empty();
    AlignmentRun run;
    const auto t0 = std::chrono::steady_clock::now();
    if (o.static_only) {
        const Site site = s.site();
        run.truth = static_truth(site, s.alpha0_rad, s.accel, s.gyro);
        run.analytic = analytic_alignment(site, run.truth.a_1c, run.truth.omega_1c);
        run.method = method_errors(site, s.alpha0_rad, run.truth, run.analytic);
    } else if (!o.data.empty()) {
        run = io::align_from_log(s, o.data, io::parse_log_format(o.data_format),
                                 want_history ? &history : nullptr);
    } else {
        run = simulate_alignment(s, want_history ? &history : nullptr);
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const bool with_filter = !o.static_only;
    if (!o.quiet && o.json != "-") {
        io::print_table(std::cout, s, run, with_filter);
        if (with_filter)
            std::cout << "time-domain run: " << s.timing.ticks_t1() << " ticks of T1"
                      << (o.data.empty() ? "" : " from " + o.data) << " in " << elapsed << " s\n";
    }
    io::OutputTransaction out;  // every output of the command, or none
    if (!o.json.empty()) {
        auto j = io::alignment_json(s, run, with_filter);
        j["scenario_file"] = o.file;
        if (!o.data.empty()) j["data_file"] = o.data;
        out.add(o.json, [j](std::ostream& os) { os << j.dump(2) << '\n'; });
    }
    if (!o.csv.empty())
        out.add(o.csv, [&](std::ostream& os) { io::write_history_csv(os, history); });
    if (!o.plot.empty())
        io::plot_with_tool(
            out, "plot_convergence.py", o.plot, "history.csv",
            [&](std::ostream& os) { io::write_history_csv(os, history); }, "result.json",
            [&](std::ostream& os) { os << io::alignment_json(s, run, with_filter).dump(2) << '\n'; });
    out.commit();
    return 0;
}

struct SimulateOptions {
    std::string file;
    std::string csv;
    std::string raw;
    std::string raw_format = "counts";
};

int run_simulate(const SimulateOptions& o) {
    const Scenario s = io::load_scenario(o.file);
    if (o.csv.empty() && o.raw.empty())
        throw io::InputError("simulate: give --csv OUT and/or --raw OUT");
    io::check_output_paths({&o.raw, &o.csv});
    std::vector<HistoryRow> history;
    std::vector<HistoryRow>* h = o.csv.empty() ? nullptr : &history;
    io::OutputTransaction out;  // both outputs or none; the raw stream's temp goes on a signal
    if (!o.raw.empty())  // the 1 kHz stream, written while it is simulated
        out.add(o.raw, [&](std::ostream& os) {
            io::LogWriter w(os, io::parse_log_format(o.raw_format), s, o.file);
            io::simulate_with_log(s, w, h);
        });
    else
        simulate_alignment(s, h);
    if (!o.csv.empty())
        out.add(o.csv, [&](std::ostream& os) { io::write_rates_csv(os, history); });
    out.commit();
    return 0;
}

struct FiltersOptions {
    std::string file;
    std::string csv_dir;
    std::string plot_dir;
};

int run_filters(const FiltersOptions& o) {
    Scenario s;
    if (!o.file.empty()) s = io::load_scenario(o.file);
    const SeedFilters f = design_seed_filters(s.filters, s.timing.t1_s, s.timing.t_s);
    const auto print = [](const char* name, const DigitalFilterDesign& d) {
        std::printf("%s: order %d, ripple %.3g dB, edge %.6g Hz, T = %.6g s, %d zeros at z = -1\n",
                    name, d.params.order, d.params.ripple_db, d.params.edge_hz, d.sample_period_s,
                    d.zeros);
        for (size_t j = 0; j < d.d.size(); ++j) std::printf("  d_%zu = % .17e\n", j, d.d[j]);
        for (size_t i = 0; i < d.b.size(); ++i) std::printf("  b_%zu = % .17e\n", i + 1, d.b[i]);
    };
    print("(7) filter at T1", f.t1);
    print("(10) filter at T", f.t);
    print("(41) filter of chi at T", f.chi);
    const int n_mean = static_cast<int>(std::lround((s.timing.duration_s - s.timing.average_from_s) / s.timing.t_s));
    std::printf("(43) running mean: n = %d samples of T = %.6g s\n", n_mean, s.timing.t_s);
    std::string dir = !o.csv_dir.empty() ? o.csv_dir : o.plot_dir;
    if (dir.empty()) return 0;
    io::OutputTransaction out;
    out.add_directory(dir);
    const double nyq1 = 0.5 / s.timing.t1_s, nyq = 0.5 / s.timing.t_s;
    const auto write = [&](const std::string& name, const std::vector<ResponsePoint>& t) {
        out.add(dir + "/" + name, [csv = response_csv(t)](std::ostream& os) { os << csv; });
    };
    write("filter_t1.csv", tabulate_response(f.t1, 1e-3, nyq1 * 0.999, 800));
    write("filter_t.csv", tabulate_response(f.t, 1e-4, nyq * 0.999, 800));
    write("filter_chi.csv", tabulate_response(f.chi, 1e-4, nyq * 0.999, 800));
    write("running_mean.csv", tabulate_running_mean(n_mean, s.timing.t_s, 1e-4, nyq * 0.999, 4000));
    if (!o.plot_dir.empty()) out.after_commit([dir] { io::run_plot_tool("plot_filters.py", {dir}); });
    out.commit();
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"sinsalign: initial alignment of a strapdown INS on an inclined launcher"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "sinsalign 0.1.0");

    AlignOptions ao;
    auto* align = app.add_subcommand("align", "align on a scenario: the seed's table, JSON, history");
    align->add_option("FILE", ao.file, "scenario file (TOML)")->required();
    align->add_option("--json", ao.json, "write the results as JSON ('-' = standard output)");
    align->add_option("--csv", ao.csv, "write the 20 Hz history of every estimate as CSV");
    align->add_option("--plot", ao.plot, "draw convergence plots into this directory");
    align->add_option("--data", ao.data,
                      "align on the sensor readings of this raw log instead of simulating them "
                      "(docs/raw_log.md; '-' = standard input)");
    align->add_option("--data-format", ao.data_format,
                      "format of --data: counts, increments or auto (from the header)")
        ->check(CLI::IsMember({"auto", "counts", "increments"}));
    align->add_flag("--static", ao.static_only, "only the static model and the analytic solution");
    align->add_flag("-q,--quiet", ao.quiet, "do not print the table");

    SimulateOptions so;
    auto* simulate = app.add_subcommand("simulate", "simulate the sensor chain: 20 Hz outputs of (9)");
    simulate->add_option("FILE", so.file, "scenario file (TOML)")->required();
    simulate->add_option("--csv", so.csv, "CSV of the 20 Hz filtered outputs");
    simulate->add_option("--raw", so.raw,
                         "write the 1 kHz sensor stream, one row per T1 tick (docs/raw_log.md)");
    simulate->add_option("--raw-format", so.raw_format,
                         "rows of --raw: counts (cumulative pulses, default) or increments "
                         "(rad, m/s per tick)")
        ->check(CLI::IsMember({"counts", "increments"}));

    FiltersOptions fo;
    auto* filters = app.add_subcommand("filters", "the designed filters: coefficients and responses");
    filters->add_option("FILE", fo.file, "scenario file (TOML); defaults when omitted");
    filters->add_option("--csv", fo.csv_dir, "write the frequency responses as CSV into this directory");
    filters->add_option("--plot", fo.plot_dir, "write CSV and draw the responses into this directory");

    // Subcommands defined in their own files store their action here; only one is ever parsed.
    std::function<int()> action;
    add_fly_command(app, action);
    add_montecarlo_command(app, action);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return io::exit_for_parse_error(app, e);
    }
    try {
        if (*align) return run_align(ao);
        if (*simulate) return run_simulate(so);
        if (*filters) return run_filters(fo);
        if (action) return action();
    } catch (const io::InputError& e) {
        std::cerr << "sinsalign: error: " << e.what() << '\n';
        return 2;
    } catch (const std::invalid_argument& e) {
        std::cerr << io::error_line(e.what()) << '\n';
        return 2;
    } catch (const std::exception& e) {
        std::cerr << io::error_line(e.what(), "internal error") << '\n';
        return 1;
    }
    return 0;
}
