// `sinsalign init [--seed-case|--real-log] [OUT]`: writes a commented scenario template (to
// standard output without OUT). --seed-case (the default): the seed's case, the contents of
// scenarios/seed.toml with its comments. --real-log: a configuration for aligning a recorded log
// (site, timing, pulse weights, filter and observer design; no simulated truth).
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "common.hpp"
#include "imu_presets.hpp"
#include "io/errors.hpp"
#include "io/noise_report.hpp"
#include "io/output.hpp"

namespace sinsalign::cli {

namespace {

// The seed's case. Keep in step with scenarios/seed.toml (test InitSeedTemplateIsTheSeedCase).
constexpr const char* kSeedTemplate =
    R"(# sinsalign scenario: the seed's case (Kalnoguz et al. (2010), section 7), written by
# `sinsalign init --seed-case`. Every key is documented in docs/scenario.md; equation numbers
# refer to the seed. Check it with `sinsalign check FILE`, run it with `sinsalign align FILE`.
# Optional tables not written here (defaults apply): [earth], [filters], [observer], [kalman],
# [dispersion] (Monte Carlo), [sway], [flight] (`sinsalign fly`); random sensor errors in
# [accel]/[gyro] (vrw_mps_rth, arw_deg_rth, bias_instability_*, bias_correlation_s).

[site]
latitude_deg = 45.0   # φ, geocentric latitude, deg, |φ| ≤ 80 (seed: 45°)
azimuth_deg = 45.0    # N, launch azimuth from north towards east, deg (seed: 45°)

[body]
# The true attitude on the launcher, arcmin: α(0) = (α_x, α_y, α_z); the body frame 1 is the
# launch frame 0 turned by Y(α_y), then Z(α_z) (the launcher's inclination), then X(α_x).
# seed: (360, 540, 2820)′ = (6°, 9°, 47°)
alpha0_arcmin = [360.0, 540.0, 2820.0]

[accel]
bias_mps2 = [0.001, 0.001, 0.001]  # Δa_1, accelerometer null offsets, body axes, m/s² (seed)
scale_error = [2e-4, 2e-4, 2e-4]   # δK_m^W, pulse-weight errors (seed)
quantum_mps = 1e-3                 # ΔW_H1, velocity pulse weight, m/s (not in the seed: typical)
disturbance_mps2 = [2.934, 2.934, 2.934]  # A, harmonic disturbance amplitudes, m/s² (seed)

[gyro]
drift_degph = [0.134, 0.134, 0.134]  # ε_1, gyro drifts, body axes, °/h (seed)
scale_error = [2e-4, 2e-4, 2e-4]     # δK_m^φ, pulse-weight errors (seed)
quantum_arcsec = 0.1                 # Δφ_H1, angle pulse weight, arcsec (not in the seed: typical)
disturbance_degph = [4.512, 4.512, 4.512]  # B, harmonic disturbance amplitudes, °/h (seed)

[disturbance]
frequency_hz = 0.25          # f, Hz (seed)
phase_deg = [0.0, 0.0, 0.0]  # Φ per axis, deg (not in the seed: zero)

[timing]
t1_s = 0.001            # T1, sensor sampling, s (seed)
t_s = 0.05              # T, alignment step, s, a whole multiple of t1_s (seed)
duration_s = 600.0      # the whole alignment, s (seed: 10 min)
average_from_s = 450.0  # start of the averaging window, s (seed: 9000 steps of T)
)";

// A configuration for a recorded log: only what an onboard system knows.
constexpr const char* kRealLogTemplate =
    R"(# sinsalign configuration for aligning a recorded sensor log, written by
# `sinsalign init --real-log`. Use it as `sinsalign align FILE --data LOG` (docs/raw_log.md).
# It holds what the onboard system knows before the first pulse: the site, the timing, the
# nominal pulse weights and the design of the filters and observers; no simulated truth
# (no [body], no sensor errors, no [disturbance]). Every key: docs/scenario.md.

[site]
latitude_deg = 45.0   # φ, geocentric latitude of the launch point, deg, |φ| ≤ 80
azimuth_deg = 45.0    # N, launch azimuth from north towards east, deg

[accel]
quantum_mps = 1e-3    # ΔW_H1, nominal velocity pulse weight (data sheet), m/s

[gyro]
quantum_arcsec = 0.1  # Δφ_H1, nominal angle pulse weight (data sheet), arcsec

[timing]
t1_s = 0.001            # T1, the log's sampling period, s
t_s = 0.05              # T, alignment step, s, a whole multiple of t1_s
duration_s = 600.0      # length of the alignment, s (a log without --from/--to must hold exactly this)
average_from_s = 450.0  # start of the averaging window, s

# The design: the defaults are written out; docs/filters.md and docs/observers.md justify them.
[filters]
t1_edge_hz = 1.0      # pass-band edge of the filter at T1, Hz
t1_ripple_db = 0.5
t_edge_hz = 0.02      # pass-band edge of the filter at T, Hz
t_ripple_db = 0.5
chi_edge_hz = 0.05    # pass-band edge of the filter of the estimates, Hz
chi_ripple_db = 0.5
compensate_sway = false  # true: turn the readings into a frame following the mean attitude (docs/sway.md)

[observer]
leveling_bandwidth_radps = 0.06
vertical_bandwidth_radps = 0.06
vertical_damping = 0.7071067811865476
azimuth_bandwidth_radps = 0.05
azimuth_damping = 0.7071067811865476
drift_bandwidth_radps = 0.05
drift_damping = 0.7071067811865476
start_s = 60.0        # the observers start here from the coarse (analytic) solution, s
)";

struct InitOptions {
    bool seed_case = false;
    bool real_log = false;
    bool force = false;
    std::string noise_from, noise_config;
    std::string imu;  ///< a grade: navigation, tactical, industrial, consumer
    SetUp set_up;
    std::string out;
};

std::string template_text(const InitOptions& o) {
    if (o.imu.empty()) return o.real_log ? kRealLogTemplate : kSeedTemplate;
    if (o.seed_case || o.real_log)
        throw io::InputError(
            "init: --imu writes a scenario of its own: drop --seed-case/--real-log");
    const ImuPreset* p = find_imu_preset(o.imu);
    if (p == nullptr)
        throw io::InputError("init: --imu " + o.imu +
                             ": expected navigation, tactical, industrial or consumer");
    return preset_scenario(*p, o.set_up);
}

int run_init(const InitOptions& o) {
    if (o.seed_case && o.real_log)
        throw io::InputError("init: give --seed-case or --real-log, not both");
    if (!o.noise_config.empty() && o.noise_from.empty())
        throw io::InputError("init: --noise-config applies to --noise-from LOG");
    std::string text = template_text(o);
    const std::string out = o.out.empty() ? "-" : o.out;
    std::error_code ec;
    if (out != "-" && !o.force && std::filesystem::is_regular_file(out, ec))
        throw io::InputError("init: " + out +
                             " exists: refusing to overwrite it (--force to "
                             "replace it)");
    io::check_output_paths({&out}, {o.noise_from, o.noise_config});
    if (!o.noise_from.empty()) {
        io::NoiseInput in;
        in.log = o.noise_from;
        in.config = o.noise_config;
        const io::NoiseReport r = io::measure_noise(in);
        for (const std::string& w : r.warnings) std::cerr << "sinsalign: warning: " << w << '\n';
        text +=
            "\n# The sensors' noise, measured (docs/noise.md): the Kalman filter's assumptions.\n" +
            io::kalman_toml(r);
    }
    io::write_file_atomically(out, [&](std::ostream& os) { os << text; });
    if (out != "-")
        std::cout << out << ": written ("
                  << (!o.imu.empty() ? o.imu + "-grade IMU"
                                     : std::string(o.real_log ? "real-log" : "seed-case"))
                  << " template" << (o.noise_from.empty() ? "" : ", [kalman] from " + o.noise_from)
                  << "; check it with `sinsalign check " << out << "`)\n";
    return 0;
}

}  // namespace

void add_init_command(CLI::App& app, Action& action) {
    const auto [init, o] = add_command<InitOptions>(
        app, action, "init", "write a commented scenario template", run_init);
    init->add_flag("--seed-case", o->seed_case, "the seed's case (default): scenarios/seed.toml");
    init->add_flag(
        "--real-log", o->real_log,
        "a configuration for aligning a recorded log: site, timing, pulse weights, design");
    init->add_option("--noise-from", o->noise_from,
                     "a static log: its measured noise (sinsalign noise) becomes the [kalman] "
                     "table");
    init->add_option("--noise-config", o->noise_config,
                     "configuration giving --noise-from's sampling period and pulse weights when "
                     "the log's metadata does not");
    init->add_option("--imu", o->imu,
                     "a simulation scenario of an IMU grade's data-sheet values on a launcher: "
                     "navigation, tactical, industrial or consumer")
        ->check(CLI::IsMember({"navigation", "tactical", "industrial", "consumer"}));
    init->add_option("--latitude", o->set_up.geodetic_latitude_deg,
                     "with --imu: the site's geodetic latitude, deg (default 45)");
    init->add_option("--azimuth", o->set_up.azimuth_deg,
                     "with --imu: the launcher's azimuth, deg from north towards east (default 0)");
    init->add_option("--elevation", o->set_up.elevation_deg,
                     "with --imu: the rocket axis's elevation above the horizontal, deg, in (10, "
                     "90] (default 60)");
    init->add_option("--duration", o->set_up.duration_s,
                     "with --imu: the alignment's length, s (default 600; the last quarter is "
                     "averaged)");
    init->add_flag("--force", o->force, "replace OUT if it exists");
    init->add_option("OUT", o->out, "file to write (default: standard output)");
}

}  // namespace sinsalign::cli
