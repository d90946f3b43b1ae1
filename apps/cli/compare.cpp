// `sinsalign compare FILE`: every registered method on the same simulated pulses, with the
// analytic limit and the information bound: a table, JSON, the errors against time as CSV and
// their figure (docs/methods.md).
#include <iostream>
#include <memory>
#include <string>

#include "common.hpp"
#include "io/compare_report.hpp"
#include "io/errors.hpp"
#include "io/output.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/estimator/methods/registry.hpp"

namespace sinsalign::cli {

namespace {

struct CompareOptions {
    std::string file;
    std::string json;
    std::string csv;
    std::string plot;
    bool quiet = false;
    RunChoice run;
};

int run_compare(const CompareOptions& o) {
    Scenario s = io::load_scenario(o.file);
    if (!s.has_truth)
        throw io::InputError(o.file +
                             ": compare needs a simulation scenario (a [body] and the "
                             "sensor errors); this file is a configuration only");
    const std::vector<std::string> inputs = {o.file};
    io::check_output_paths({&o.json, &o.csv}, inputs);
    io::check_output_directory(o.plot, {"compare.csv", "compare.json"}, inputs);
    const bool want_history = !o.csv.empty() || !o.plot.empty();
    const RunOptions ro = run_options(o.run, s, want_history);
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
        io::plot_with_tool(
            out, "plot_compare.py", o.plot, "compare.csv",
            [&](std::ostream& os) { io::write_comparison_csv(os, s, c); }, "compare.json",
            [&](std::ostream& os) { os << json().dump(2) << '\n'; });
    out.commit();
    return 0;
}

}  // namespace

void add_compare_command(CLI::App& app, Action& action) {
    auto o = std::make_shared<CompareOptions>();
    auto* cmp = app.add_subcommand(
        "compare",
        "every alignment method on the same pulses, with the analytic limit and the "
        "information bound");
    cmp->add_option("FILE", o->file, "scenario file (TOML)")->required();
    cmp->add_option("--json", o->json, "write methods.<name>, the limit and the bound as JSON");
    cmp->add_option("--csv", o->csv, "write every method's error against time (20 Hz) as CSV");
    cmp->add_option("--plot", o->plot, "draw the errors against time into this directory");
    cmp->add_flag("-q,--quiet", o->quiet, "do not print the table");
    add_run_options(cmp, o->run, false, true);
    cmp->callback([o, &action] { action = [o] { return run_compare(*o); }; });
}

}  // namespace sinsalign::cli
