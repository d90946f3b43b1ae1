// `sinsalign check FILE`: reads and validates a scenario without running it. Valid: one line
// "FILE: valid (summary)" on standard output, exit 0. Not: the reader's messages, one line per
// problem on standard error, exit 2.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "io/check_report.hpp"
#include "io/errors.hpp"
#include "io/scenario_toml.hpp"

namespace sinsalign::cli {

namespace {

int run_check(const std::string& file) {
    try {
        const Scenario s = io::load_scenario(file);
        std::cout << file << ": valid (" << io::check_summary(s) << ")\n";
        for (const std::string& l : io::check_set_up_lines(s)) std::cout << l << '\n';
        return 0;
    } catch (const io::InputError& e) {
        for (const std::string& p : e.problems()) std::cerr << p << '\n';
        return 2;
    }
}

}  // namespace

void add_check_command(CLI::App& app, Action& action) {
    const auto [check, file] = add_command<std::string>(
        app, action, "check", "validate a scenario file without running it", run_check);
    check->add_option("FILE", *file, "scenario file (TOML)")->required();
}

}  // namespace sinsalign::cli
