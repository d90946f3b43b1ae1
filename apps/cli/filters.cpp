// `sinsalign filters [FILE]`: the designed filters (7), (10), (41) and the running mean (43):
// coefficients, frequency responses as CSV and their plots.
#include "sinsalign/estimator/filters.hpp"

#include <cstdio>
#include <memory>
#include <string>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/scenario_toml.hpp"
#include "plot_options.hpp"

namespace sinsalign::cli {

namespace {

struct FiltersOptions {
    std::string file;
    std::string csv_dir;
    std::string plot_dir;
    io::PlotStyle plot_style;
};

int run_filters(const FiltersOptions& o) {
    Scenario s;
    if (!o.file.empty()) s = io::load_scenario(o.file);
    const std::vector<std::string> names = {"filter_t1.csv", "filter_t.csv", "filter_chi.csv",
                                            "running_mean.csv"};
    io::check_output_directory(!o.csv_dir.empty() ? o.csv_dir : o.plot_dir, names, {o.file});
    const SeedFilters f =
        design_seed_filters(s.filters, s.timing.sample_period_s, s.timing.step_period_s);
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
    const int n_mean = static_cast<int>(
        std::lround((s.timing.duration_s - s.timing.average_from_s) / s.timing.step_period_s));
    std::printf("(43) running mean: n = %d samples of T = %.6g s\n", n_mean,
                s.timing.step_period_s);
    std::string dir = !o.csv_dir.empty() ? o.csv_dir : o.plot_dir;
    if (dir.empty()) return 0;
    io::OutputTransaction out;  // every file of the command, or none
    out.forbid_inputs({o.file});
    out.add_directory(dir);
    const double nyq1 = 0.5 / s.timing.sample_period_s, nyq = 0.5 / s.timing.step_period_s;
    const auto write = [&](const std::string& name, const std::vector<ResponsePoint>& t) {
        out.add(dir + "/" + name, [csv = response_csv(t)](std::ostream& os) { os << csv; });
    };
    write("filter_t1.csv", tabulate_response(f.t1, 1e-3, nyq1 * 0.999, 800));
    write("filter_t.csv", tabulate_response(f.t, 1e-4, nyq * 0.999, 800));
    write("filter_chi.csv", tabulate_response(f.chi, 1e-4, nyq * 0.999, 800));
    write("running_mean.csv",
          tabulate_running_mean(n_mean, s.timing.step_period_s, 1e-4, nyq * 0.999, 4000));
    if (!o.plot_dir.empty()) {
        io::PlotStyle style = o.plot_style;
        style.title = o.file.empty() ? "default design" : io::scenario_title(o.file);
        std::vector<std::string> options = {"--out", o.plot_dir};
        for (const std::string& a : io::plot_style_args(style)) options.push_back(a);
        out.after_commit([dir, options] { io::run_plot_tool("plot_filters.py", {dir}, options); });
    }
    out.commit();
    return 0;
}

}  // namespace

void add_filters_command(CLI::App& app, Action& action) {
    const auto [filters, o] = add_command<FiltersOptions>(
        app, action, "filters", "the designed filters: coefficients and responses", run_filters);
    filters->add_option("FILE", o->file, "scenario file (TOML); defaults when omitted");
    filters->add_option("--csv", o->csv_dir,
                        "write the frequency responses as CSV into this directory");
    filters->add_option("--plot", o->plot_dir,
                        "write CSV and draw the responses into this directory");
    add_plot_format_option(filters, o->plot_style);
}

}  // namespace sinsalign::cli
