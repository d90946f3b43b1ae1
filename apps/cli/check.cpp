// `sinsalign check FILE`: reads and validates a scenario without running it. Valid: one line
// "FILE: valid (summary)" on standard output, exit 0. Not: the reader's messages, one line per
// problem on standard error, exit 2.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "common.hpp"
#include "io/errors.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::cli {

namespace {

std::string summary(const Scenario& s) {
    using namespace sinsalign::units;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "latitude %.6g deg, azimuth %.6g deg; %.6g s at T = %.6g s, T1 = %.6g s, "
                  "averaging from %.6g s",
                  rad_to_deg(s.latitude_rad), rad_to_deg(s.azimuth_rad), s.timing.duration_s,
                  s.timing.t_s, s.timing.t1_s, s.timing.average_from_s);
    std::string out = buf;
    if (s.has_truth) {
        std::snprintf(buf, sizeof buf, "; simulated truth, alpha(0) (%.6g, %.6g, %.6g) arcmin",
                      rad_to_arcmin(s.alpha0_rad.x()), rad_to_arcmin(s.alpha0_rad.y()),
                      rad_to_arcmin(s.alpha0_rad.z()));
        out += buf;
    } else {
        out += "; no truth (aligns recorded logs only)";
    }
    const Dispersion& d = s.dispersion;
    const bool dispersed = d.accel_bias_sigma_mps2.any() || d.gyro_drift_sigma_radps.any() ||
                           d.accel_scale_sigma.any() || d.gyro_scale_sigma.any() ||
                           d.alpha0_sigma_rad.any() || d.phase_uniform;
    if (dispersed) out += "; dispersion";
    if (s.random.any()) out += "; random sensor errors";
    if (s.flight.present) {
        std::snprintf(buf, sizeof buf, "; flight %.6g s", s.flight.duration_s);
        out += buf;
    }
    if (s.compensate_sway) out += "; sway compensation";
    return out;
}

int run_check(const std::string& file) {
    try {
        const Scenario s = io::load_scenario(file);
        std::cout << file << ": valid (" << summary(s) << ")\n";
        return 0;
    } catch (const io::InputError& e) {
        for (const std::string& p : e.problems()) std::cerr << p << '\n';
        return 2;
    }
}

}  // namespace

void add_check_command(CLI::App& app, Action& action) {
    auto file = std::make_shared<std::string>();
    auto* check = app.add_subcommand("check", "validate a scenario file without running it");
    check->add_option("FILE", *file, "scenario file (TOML)")->required();
    check->callback([file, &action] { action = [file] { return run_check(*file); }; });
}

}  // namespace sinsalign::cli
