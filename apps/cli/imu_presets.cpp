// The IMU presets of `init --imu` (imu_presets.hpp).
#include "imu_presets.hpp"

#include <array>
#include <cmath>
#include <cstdio>

#include "io/errors.hpp"
#include "sinsalign/core/earth.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::cli {

namespace {

constexpr double kMicroG = 9.80665e-6;  // m/s² per µg (standard gravity)

// Typical data-sheet values of each grade: in-run bias 1σ, ARW, bias instability of the gyros;
// bias, VRW (noise density), bias instability of the accelerometers.
constexpr std::array<ImuPreset, 4> kPresets = {{
    {"navigation",
     "ring-laser or navigation FOG gyros, quartz or silicon navigation accelerometers", 0.01, 0.002,
     0.003, 25.0, 10.0, 5.0, 300.0, 0.1, 1e-4},
    {"tactical", "tactical FOG or high-end MEMS gyros, tactical accelerometers", 1.0, 0.1, 0.5,
     1000.0, 50.0, 50.0, 100.0, 0.01, 1e-4},
    {"industrial", "industrial MEMS", 10.0, 0.3, 3.0, 5000.0, 100.0, 100.0, 50.0, 0.01, 1e-4},
    {"consumer", "consumer MEMS (cannot find north: the check says so)", 20.0, 1.0, 10.0, 10000.0,
     200.0, 1000.0, 20.0, 0.01, 1e-4},
}};

std::string num(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    std::string s = buf;
    if (s.find_first_of(".en") == std::string::npos) s += ".0";  // a float for the reader
    return s;
}

std::string triple(double v) { return "[" + num(v) + ", " + num(v) + ", " + num(v) + "]"; }

void check_set_up(const SetUp& u) {
    if (!(std::abs(u.geodetic_latitude_deg) <= 80.0))
        throw io::InputError("init: --latitude " + num(u.geodetic_latitude_deg) +
                             ": must be in [-80, 80] deg (the azimuth comes from the horizontal "
                             "Earth rate, eq. (24)-(27))");
    if (!(u.elevation_deg > 10.0 && u.elevation_deg <= 90.0))
        throw io::InputError("init: --elevation " + num(u.elevation_deg) +
                             ": must be in (10, 90] deg (the rocket axis above the horizon; "
                             "the tilt from the vertical is below 80 deg)");
    if (!std::isfinite(u.azimuth_deg))
        throw io::InputError("init: --azimuth must be a finite angle in degrees");
    if (!(u.duration_s >= 100.0 && u.duration_s <= 1e5))
        throw io::InputError("init: --duration " + num(u.duration_s) +
                             ": must be in [100, 100000] s (the observers start at 60 s, the "
                             "averaging at three quarters of the record)");
}

}  // namespace

const ImuPreset* find_imu_preset(const std::string& name) {
    for (const ImuPreset& p : kPresets)
        if (name == p.name) return &p;
    return nullptr;
}

double geocentric_from_geodetic(double geodetic_rad, double e2) {
    double phi = geodetic_rad;
    for (int i = 0; i < 50; ++i) phi = geodetic_rad - 0.5 * e2 * std::sin(2.0 * phi);
    return phi;
}

namespace {

std::string header_part(const ImuPreset& p, const SetUp& u, double lat_deg) {
    std::string s;
    s += "# sinsalign scenario: a " + std::string(p.name) + "-grade IMU (" + p.example +
         ")\n# on a launcher, written by `sinsalign init --imu " + p.name +
         "`. The sensor values are typical\n# data-sheet values of the grade: replace them with "
         "your IMU's. Every key: docs/scenario.md.\n# Run it: `sinsalign check FILE`, "
         "`sinsalign compare FILE --runs 200 --seed 1`.\n\n";
    s += "[site]\n";
    char lat[40];
    std::snprintf(lat, sizeof lat, "%.15g", lat_deg);
    s += "latitude_deg = " + std::string(lat) + "  # geocentric phi of the geodetic " +
         num(u.geodetic_latitude_deg) + " deg (phi + mu, eq. (1))\n";
    s += "azimuth_deg = " + num(u.azimuth_deg) +
         "  # N: the launcher's azimuth, the rocket axis's, from north towards east\n\n";
    s += "[body]\n# The rocket axis y1 at elevation " + num(u.elevation_deg) + " deg, azimuth " +
         num(u.azimuth_deg) +
         " deg: alpha_z = -(90 - elevation) tips y1\n# towards the launch azimuth "
         "(docs/cli.md, \"Attitude in NED\").\n";
    s += "alpha0_deg = [0.0, 0.0, " + num(-(90.0 - u.elevation_deg)) + "]\n\n";
    return s;
}

std::string sensors_part(const ImuPreset& p) {
    const double bias = p.accel_bias_ug * kMicroG, vrw = p.accel_vrw_ug_rhz * kMicroG * 60.0;
    const double inst = p.accel_instability_ug * kMicroG;
    std::string s;
    s += "[accel]\nbias_mps2 = [0.0, 0.0, 0.0]  # nominal; the bias spread is in [dispersion]\n";
    s += "scale_error = [0.0, 0.0, 0.0]\nquantum_mps = " + num(p.accel_quantum_mps) +
         "  # velocity pulse weight, m/s\ndisturbance_mps2 = [0.0, 0.0, 0.0]\n";
    s += "vrw_mps_rth = " + num(vrw) + "  # " + num(p.accel_vrw_ug_rhz) + " ug/rHz\n";
    s += "bias_instability_mps2 = " + num(inst) + "  # " + num(p.accel_instability_ug) + " ug\n";
    s += "bias_correlation_s = " + num(p.correlation_s) + "\n\n";
    s += "[gyro]\ndrift_degph = [0.0, 0.0, 0.0]  # nominal; the drift spread is in [dispersion]\n";
    s += "scale_error = [0.0, 0.0, 0.0]\nquantum_arcsec = " + num(p.gyro_quantum_arcsec) +
         "  # angle pulse weight, arcsec\ndisturbance_degph = [0.0, 0.0, 0.0]\n";
    s += "arw_deg_rth = " + num(p.gyro_arw_deg_rth) + "  # angle random walk, deg/rh\n";
    s += "bias_instability_degph = " + num(p.gyro_instability_degph) + "\n";
    s += "bias_correlation_s = " + num(p.correlation_s) + "\n\n";
    s += "[disturbance]  # none: a still pad (add [sway] for a swaying launcher, docs/sway.md)\n"
         "frequency_hz = 0.25\nphase_deg = [0.0, 0.0, 0.0]\n\n";
    s += "[dispersion]  # each Monte Carlo run draws its instrument: the data sheet's 1-sigma "
         "biases\naccel_bias_sigma_mps2 = " +
         triple(bias) + "  # " + num(p.accel_bias_ug) +
         " ug\ngyro_drift_sigma_degph = " + triple(p.gyro_bias_degph) + "\n\n";
    return s;
}

std::string timing_part(const SetUp& u) {
    const double t = 0.05;
    const double d = std::round(u.duration_s / t) * t;
    const double avg = std::round(0.75 * d / t) * t;
    return "[timing]\nt1_s = 0.001\nt_s = 0.05\nduration_s = " + num(d) +
           "  # the alignment's length, s\naverage_from_s = " + num(avg) +
           "  # the last quarter is averaged (42)\n";
}

}  // namespace

std::string preset_scenario(const ImuPreset& p, const SetUp& u) {
    check_set_up(u);
    const EarthConstants earth{};
    const double lat = units::rad_to_deg(geocentric_from_geodetic(
        units::deg_to_rad(u.geodetic_latitude_deg), earth.eccentricity_sq));
    return header_part(p, u, lat) + sensors_part(p) + timing_part(u);
}

}  // namespace sinsalign::cli
