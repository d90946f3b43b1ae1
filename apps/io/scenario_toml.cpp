// The TOML scenario contract (docs/scenario.md). One schema table below lists every table and
// key, its unit, whether it is required and where it goes in the Scenario; the reader walks the
// file against it, converts units once (units.hpp) and collects every problem before throwing.
#include "io/scenario_toml.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/scenario_limits.hpp"
#include "io/toml_show.hpp"
#include "sinsalign/core/earth.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::io {

namespace {

using namespace sinsalign::units;

enum class Kind { Number, Vector, Flag, Node };

using NumberSetter = void (*)(Scenario&, double);
using VectorSetter = void (*)(Scenario&, const Vec3&);
using FlagSetter = void (*)(Scenario&, bool);
/// Reads a node of its own type; returns what is wrong with it ("" when it is fine).
using NodeSetter = std::string (*)(Scenario&, const toml::node&);

/// One key of the contract.
struct Field {
    std::string_view key;
    Kind kind = Kind::Number;
    bool required = false;
    std::string_view what;  ///< symbol, unit and range, for "missing key" messages
    std::string_view unit;  ///< unit, for type messages
    NumberSetter number = nullptr;
    VectorSetter vector = nullptr;
    FlagSetter flag = nullptr;
    /// A truth key (docs/scenario.md): all of them or none (a configuration that only aligns
    /// logs); required when the scenario is a simulation.
    bool truth = false;
    NodeSetter node = nullptr;
};

Field req_num(std::string_view key, std::string_view what, std::string_view unit, NumberSetter f) {
    return Field{key, Kind::Number, true, what, unit, f, nullptr, nullptr};
}
Field opt_num(std::string_view key, std::string_view what, std::string_view unit, NumberSetter f) {
    return Field{key, Kind::Number, false, what, unit, f, nullptr, nullptr};
}
Field opt_vec(std::string_view key, std::string_view what, std::string_view unit, VectorSetter f) {
    return Field{key, Kind::Vector, false, what, unit, nullptr, f, nullptr};
}
Field opt_flag(std::string_view key, std::string_view what, FlagSetter f) {
    return Field{key, Kind::Flag, false, what, "true or false", nullptr, nullptr, f};
}
Field truth_vec(std::string_view key, std::string_view what, std::string_view unit,
                VectorSetter f) {
    Field x{key, Kind::Vector, false, what, unit, nullptr, f, nullptr};
    x.truth = true;
    return x;
}
Field truth_num(std::string_view key, std::string_view what, std::string_view unit,
                NumberSetter f) {
    Field x{key, Kind::Number, false, what, unit, f, nullptr, nullptr};
    x.truth = true;
    return x;
}
Field opt_node(std::string_view key, std::string_view what, NodeSetter f) {
    Field x{key, Kind::Node, false, what, "", nullptr, nullptr, nullptr};
    x.node = f;
    return x;
}

/// [imu] axes = ["-y", "x", "z"]: body axis i is the signed IMU axis named i-th.
std::string read_imu_axes(Scenario& s, const toml::node& n) {
    const char* want =
        "must be an array of 3 strings naming the IMU axis of body x1, y1, z1, each \"x\", "
        "\"y\" or \"z\" with an optional sign, e.g. [\"-y\", \"x\", \"z\"]";
    const toml::array* a = n.as_array();
    if (a == nullptr || a->size() != 3) return want;
    ImuAxes m = s.imu;
    bool used[3] = {false, false, false};
    for (std::size_t i = 0; i < 3; ++i) {
        const auto* str = (*a)[i].as_string();
        if (str == nullptr) return want;
        std::string t = str->get();
        int sign = 1;
        if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
            sign = t[0] == '-' ? -1 : 1;
            t.erase(0, 1);
        }
        if (t.size() != 1 || (t[0] != 'x' && t[0] != 'y' && t[0] != 'z')) return want;
        const int axis = t[0] - 'x';
        if (used[axis])
            return std::string("must name each IMU axis x, y, z exactly once ('") + t[0] +
                   "' is named twice)";
        used[axis] = true;
        m.axis[i] = axis;
        m.sign[i] = sign;
    }
    s.imu.axis = m.axis;
    s.imu.sign = m.sign;
    return "";
}

std::string read_imu_rows(Scenario& s, const toml::node& n) {
    const auto* str = n.as_string();
    if (str != nullptr && str->get() == "increments") {
        s.imu.rates = false;
        return "";
    }
    if (str != nullptr && str->get() == "rates") {
        s.imu.rates = true;
        return "";
    }
    return "must be \"increments\" (rad, m/s per row) or \"rates\" (rad/s, m/s^2, times "
           "timing.t1_s)";
}

/// One table of the contract.
struct TableSpec {
    std::string_view name;
    bool required = false;
    std::vector<Field> fields;
    void (*on_present)(Scenario&) = nullptr;
};

Vec3 map3(const Vec3& v, double (*f)(double)) { return Vec3(f(v.x()), f(v.y()), f(v.z())); }

TableSpec site_table() {
    return {
        "site",
        true,
        {
            opt_num("latitude_deg",
                    "phi, geocentric latitude, deg, |phi| <= 80 (the seed's; or "
                    "geodetic_latitude_deg)",
                    "deg", [](Scenario& s, double v) { s.latitude_rad = deg_to_rad(v); }),
            opt_num("geodetic_latitude_deg",
                    "geodetic latitude (GNSS, survey), deg, |.| <= 80; gravity is then WGS-84's "
                    "normal gravity at height_m (instead of latitude_deg)",
                    "deg",
                    [](Scenario& s, double v) {
                        s.geodetic_site = true;
                        s.geodetic_latitude_rad = deg_to_rad(v);
                    }),
            opt_num("height_m",
                    "height above the WGS-84 ellipsoid, m, in [-500, 9000] (with "
                    "geodetic_latitude_deg)",
                    "m", [](Scenario& s, double v) { s.height_m = v; }),
            req_num("azimuth_deg", "N, launch azimuth from north towards east, deg", "deg",
                    [](Scenario& s, double v) { s.azimuth_rad = deg_to_rad(v); }),
        }};
}

TableSpec body_table() {
    return {
        "body",
        false,
        {
            truth_vec("alpha0_arcmin", "alpha(0) = (alpha_x, alpha_y, alpha_z), 3 numbers, arcmin",
                      "arcmin",
                      [](Scenario& s, const Vec3& v) { s.alpha0_rad = map3(v, arcmin_to_rad); }),
            truth_vec("alpha0_deg", "alpha(0) = (alpha_x, alpha_y, alpha_z), 3 numbers, deg", "deg",
                      [](Scenario& s, const Vec3& v) { s.alpha0_rad = map3(v, deg_to_rad); }),
        }};
}

TableSpec accel_table() {
    return {"accel",
            true,
            {
                truth_vec("bias_mps2", "Delta a_1, 3 numbers, m/s^2, |.| < 0.5", "m/s^2",
                          [](Scenario& s, const Vec3& v) { s.accel.bias = v; }),
                truth_vec("scale_error", "dK_m^W, 3 numbers, |.| < 0.1", "1",
                          [](Scenario& s, const Vec3& v) { s.accel.scale_error = v; }),
                req_num("quantum_mps", "Delta W_H1, velocity pulse weight, m/s, in (0, 1)", "m/s",
                        [](Scenario& s, double v) { s.pulses.accel_mps = v; }),
                truth_vec("disturbance_mps2", "A, 3 numbers, m/s^2, >= 0", "m/s^2",
                          [](Scenario& s, const Vec3& v) { s.accel.disturbance = v; }),
                opt_num("vrw_mps_rth", "velocity random walk, m/s/sqrt(h), >= 0", "m/s/sqrt(h)",
                        [](Scenario& s, double v) {
                            s.random.accel_vrw_mpsprs = mps_rth_to_mps_rts(v);
                        }),
                opt_num("bias_instability_mps2", "Gauss-Markov sigma, m/s^2, >= 0", "m/s^2",
                        [](Scenario& s, double v) { s.random.accel_bias_instability_mps2 = v; }),
                opt_num("bias_correlation_s", "Gauss-Markov tau, s", "s",
                        [](Scenario& s, double v) { s.random.accel_bias_correlation_s = v; }),
            }};
}

TableSpec gyro_table() {
    return {
        "gyro",
        true,
        {
            truth_vec("drift_degph", "epsilon_1, 3 numbers, deg/h, |.| < 100", "deg/h",
                      [](Scenario& s, const Vec3& v) { s.gyro.bias = map3(v, degph_to_radps); }),
            truth_vec("scale_error", "dK_m^phi, 3 numbers, |.| < 0.1", "1",
                      [](Scenario& s, const Vec3& v) { s.gyro.scale_error = v; }),
            req_num("quantum_arcsec", "Delta phi_H1, angle pulse weight, arcsec, in (0, 100)",
                    "arcsec", [](Scenario& s, double v) { s.pulses.gyro_rad = arcsec_to_rad(v); }),
            truth_vec(
                "disturbance_degph", "B, 3 numbers, deg/h, >= 0", "deg/h",
                [](Scenario& s, const Vec3& v) { s.gyro.disturbance = map3(v, degph_to_radps); }),
            opt_num(
                "arw_deg_rth", "angle random walk, deg/sqrt(h), >= 0", "deg/sqrt(h)",
                [](Scenario& s, double v) { s.random.gyro_arw_radprs = deg_rth_to_rad_rts(v); }),
            opt_num("bias_instability_degph", "Gauss-Markov sigma, deg/h, >= 0", "deg/h",
                    [](Scenario& s, double v) {
                        s.random.gyro_bias_instability_radps = degph_to_radps(v);
                    }),
            opt_num("bias_correlation_s", "Gauss-Markov tau, s", "s",
                    [](Scenario& s, double v) { s.random.gyro_bias_correlation_s = v; }),
        }};
}

TableSpec disturbance_table() {
    return {"disturbance",
            false,
            {
                truth_num("frequency_hz", "f, Hz, >= 0", "Hz",
                          [](Scenario& s, double v) { s.disturbance_frequency_hz = v; }),
                truth_vec("phase_deg", "Phi, 3 numbers, deg", "deg",
                          [](Scenario& s, const Vec3& v) {
                              s.disturbance_phase_rad = map3(v, deg_to_rad);
                          }),
            }};
}

TableSpec imu_table() {
    return {"imu",
            false,
            {
                opt_node("axes", "the IMU axis of body x1, y1, z1, e.g. [\"-y\", \"x\", \"z\"]",
                         read_imu_axes),
                opt_node("rows", "\"increments\" or \"rates\"", read_imu_rows),
                opt_vec("lever_arm_m",
                        "r, the sensors' position from the launcher's pivot, body axes, m (i0kf "
                        "holds its lever-arm estimate near it; unset, it estimates r)",
                        "m",
                        [](Scenario& s, const Vec3& v) {
                            s.lever_arm_m = v;
                            s.lever_arm_known = true;
                        }),
            },
            [](Scenario& s) { s.imu.present = true; }};
}

TableSpec timing_table() {
    return {
        "timing",
        true,
        {
            req_num("t1_s", "T1, s, > 0", "s",
                    [](Scenario& s, double v) { s.timing.sample_period_s = v; }),
            req_num("t_s", "T, s, > 0, a whole multiple of t1_s", "s",
                    [](Scenario& s, double v) { s.timing.step_period_s = v; }),
            opt_num("duration_s",
                    "whole alignment, s, a whole multiple of t_s (a configuration without truth: "
                    "optional, the log's window)",
                    "s", [](Scenario& s, double v) { s.timing.duration_s = v; }),
            opt_num("average_from_s",
                    "start of the averaging window (42), s, < duration_s (a configuration "
                    "without truth: optional, 0.75 duration_s)",
                    "s", [](Scenario& s, double v) { s.timing.average_from_s = v; }),
        }};
}

TableSpec earth_table() {
    return {"earth",
            false,
            {
                opt_num("g_equator_mps2", "g_e, m/s^2", "m/s^2",
                        [](Scenario& s, double v) { s.earth.g_equator_mps2 = v; }),
                opt_num("gravity_beta", "beta", "1",
                        [](Scenario& s, double v) { s.earth.gravity_beta = v; }),
                opt_num("omega_radps", "Omega, rad/s", "rad/s",
                        [](Scenario& s, double v) { s.earth.omega_radps = v; }),
                opt_num("eccentricity_sq", "e^2", "1",
                        [](Scenario& s, double v) { s.earth.eccentricity_sq = v; }),
                opt_num("semi_major_axis_m", "a, m", "m",
                        [](Scenario& s, double v) { s.earth.semi_major_axis_m = v; }),
            }};
}

TableSpec filters_table() {
    return {"filters",
            false,
            {
                opt_num("t1_edge_hz", "edge of the T1 filter (6)-(7), Hz", "Hz",
                        [](Scenario& s, double v) { s.filters.t1.edge_hz = v; }),
                opt_num("t1_ripple_db", "ripple of the T1 filter, dB", "dB",
                        [](Scenario& s, double v) { s.filters.t1.ripple_db = v; }),
                opt_num("t_edge_hz", "edge of the T filter (9)-(10), Hz", "Hz",
                        [](Scenario& s, double v) { s.filters.t.edge_hz = v; }),
                opt_num("t_ripple_db", "ripple of the T filter, dB", "dB",
                        [](Scenario& s, double v) { s.filters.t.ripple_db = v; }),
                opt_num("chi_edge_hz", "edge of the chi filter (40)-(41), Hz", "Hz",
                        [](Scenario& s, double v) { s.filters.chi.edge_hz = v; }),
                opt_num("chi_ripple_db", "ripple of the chi filter, dB", "dB",
                        [](Scenario& s, double v) { s.filters.chi.ripple_db = v; }),
                opt_flag("compensate_sway",
                         "true or false: turn the readings into a frame that follows the mean "
                         "attitude before the filters (docs/sway.md)",
                         [](Scenario& s, bool v) { s.compensate_sway = v; }),
            }};
}

TableSpec observer_table() {
    return {"observer",
            false,
            {
                opt_num("leveling_bandwidth_radps", "rad/s", "rad/s",
                        [](Scenario& s, double v) { s.observer.leveling_bandwidth_radps = v; }),
                opt_num("vertical_bandwidth_radps", "rad/s", "rad/s",
                        [](Scenario& s, double v) { s.observer.vertical_bandwidth_radps = v; }),
                opt_num("vertical_damping", "1", "1",
                        [](Scenario& s, double v) { s.observer.vertical_damping = v; }),
                opt_num("azimuth_bandwidth_radps", "rad/s", "rad/s",
                        [](Scenario& s, double v) { s.observer.azimuth_bandwidth_radps = v; }),
                opt_num("azimuth_damping", "1", "1",
                        [](Scenario& s, double v) { s.observer.azimuth_damping = v; }),
                opt_num("drift_bandwidth_radps", "rad/s", "rad/s",
                        [](Scenario& s, double v) { s.observer.drift_bandwidth_radps = v; }),
                opt_num("drift_damping", "1", "1",
                        [](Scenario& s, double v) { s.observer.drift_damping = v; }),
                opt_num("filter_start_s", "s", "s",
                        [](Scenario& s, double v) { s.observer.filter_start_s = v; }),
                opt_num("coarse_from_s", "s", "s",
                        [](Scenario& s, double v) { s.observer.coarse_from_s = v; }),
                opt_num("start_s", "s", "s", [](Scenario& s, double v) { s.observer.start_s = v; }),
            }};
}

TableSpec dispersion_table() {
    return {"dispersion",
            false,
            {
                opt_vec("accel_bias_sigma_mps2", "3 numbers, m/s^2", "m/s^2",
                        [](Scenario& s, const Vec3& v) { s.dispersion.accel_bias_sigma_mps2 = v; }),
                opt_vec("gyro_drift_sigma_degph", "3 numbers, deg/h", "deg/h",
                        [](Scenario& s, const Vec3& v) {
                            s.dispersion.gyro_drift_sigma_radps = map3(v, degph_to_radps);
                        }),
                opt_vec("accel_scale_sigma", "3 numbers", "1",
                        [](Scenario& s, const Vec3& v) { s.dispersion.accel_scale_sigma = v; }),
                opt_vec("gyro_scale_sigma", "3 numbers", "1",
                        [](Scenario& s, const Vec3& v) { s.dispersion.gyro_scale_sigma = v; }),
                opt_vec("alpha0_sigma_arcmin", "3 numbers, arcmin", "arcmin",
                        [](Scenario& s, const Vec3& v) {
                            s.dispersion.alpha0_sigma_rad = map3(v, arcmin_to_rad);
                        }),
                opt_flag("phase_uniform", "true or false",
                         [](Scenario& s, bool v) { s.dispersion.phase_uniform = v; }),
            }};
}

TableSpec sway_table() {
    return {
        "sway",
        false,
        {
            opt_vec(
                "amplitude_arcsec",
                "a = (a_x, a_y, a_z), harmonic sway about the body axes, arcsec", "arcsec",
                [](Scenario& s, const Vec3& v) { s.sway.amplitude_rad = map3(v, arcsec_to_rad); }),
            opt_num("frequency_hz", "f, Hz", "Hz",
                    [](Scenario& s, double v) { s.sway.frequency_hz = v; }),
            opt_vec("phase_deg", "phases of the three axes, deg", "deg",
                    [](Scenario& s, const Vec3& v) { s.sway.phase_rad = map3(v, deg_to_rad); }),
            opt_vec("lever_arm_m", "the sensors' position from the pivot, body axes, m", "m",
                    [](Scenario& s, const Vec3& v) { s.sway.lever_arm_m = v; }),
            opt_vec(
                "random_rms_arcsec", "RMS of the random (wind) sway per axis, arcsec", "arcsec",
                [](Scenario& s, const Vec3& v) { s.sway.random_rms_rad = map3(v, arcsec_to_rad); }),
            opt_num("random_frequency_hz", "natural frequency of the wind response, Hz", "Hz",
                    [](Scenario& s, double v) { s.sway.random_frequency_hz = v; }),
            opt_num("random_damping", "damping ratio of the wind response", "1",
                    [](Scenario& s, double v) { s.sway.random_damping = v; }),
        }};
}

TableSpec kalman_table() {
    return {
        "kalman",
        false,
        {
            opt_num(
                "gyro_arw_deg_rth", "angle random walk assumed, deg/sqrt(h)", "deg/sqrt(h)",
                [](Scenario& s, double v) { s.kalman.gyro_arw_radprs = deg_rth_to_rad_rts(v); }),
            opt_num(
                "accel_vrw_mps_rth", "velocity random walk assumed, m/s/sqrt(h)", "m/s/sqrt(h)",
                [](Scenario& s, double v) { s.kalman.accel_vrw_mpsprs = mps_rth_to_mps_rts(v); }),
            opt_num("gyro_bias_instability_degph", "Gauss-Markov sigma assumed, deg/h", "deg/h",
                    [](Scenario& s, double v) {
                        s.kalman.gyro_bias_instability_radps = degph_to_radps(v);
                    }),
            opt_num("gyro_bias_correlation_s", "its tau, s", "s",
                    [](Scenario& s, double v) { s.kalman.gyro_bias_correlation_s = v; }),
            opt_num("accel_bias_instability_mps2", "Gauss-Markov sigma assumed, m/s^2", "m/s^2",
                    [](Scenario& s, double v) { s.kalman.accel_bias_instability_mps2 = v; }),
            opt_num("accel_bias_correlation_s", "its tau, s", "s",
                    [](Scenario& s, double v) { s.kalman.accel_bias_correlation_s = v; }),
            opt_num(
                "disturbance_gyro_degph", "upper bound of the rate disturbance, deg/h", "deg/h",
                [](Scenario& s, double v) { s.kalman.disturbance_gyro_radps = degph_to_radps(v); }),
            opt_num("disturbance_accel_mps2", "upper bound of the acceleration disturbance, m/s^2",
                    "m/s^2", [](Scenario& s, double v) { s.kalman.disturbance_accel_mps2 = v; }),
            opt_num("disturbance_min_frequency_hz", "lowest disturbance frequency, Hz", "Hz",
                    [](Scenario& s, double v) { s.kalman.disturbance_min_frequency_hz = v; }),
        }};
}

TableSpec i0kf_table() {
    return {
        "i0kf",
        false,
        {
            opt_num("disturbance_accel_mps2",
                    "upper bound of the translational disturbance (3) assumed, m/s^2", "m/s^2",
                    [](Scenario& s, double v) { s.i0kf.disturbance_accel_mps2 = v; }),
            opt_num("disturbance_min_frequency_hz", "its lowest frequency, Hz", "Hz",
                    [](Scenario& s, double v) { s.i0kf.disturbance_min_frequency_hz = v; }),
            opt_num("disturbance_damping", "damping ratio of its DC-free model", "1",
                    [](Scenario& s, double v) { s.i0kf.disturbance_damping = v; }),
            opt_num("sway_velocity_mps", "bound of the velocity the sway leaves, m/s", "m/s",
                    [](Scenario& s, double v) { s.i0kf.sway_velocity_mps = v; }),
            opt_num("sway_frequency_hz", "centre of its DC-free model, Hz", "Hz",
                    [](Scenario& s, double v) { s.i0kf.sway_frequency_hz = v; }),
            opt_num("sway_angle_arcsec", "bound of the vertical sway angle, arcsec", "arcsec",
                    [](Scenario& s, double v) { s.i0kf.sway_angle_rad = arcsec_to_rad(v); }),
            opt_num("lever_arm_prior_m", "sigma of the lever arm's prior when not configured, m",
                    "m", [](Scenario& s, double v) { s.i0kf.lever_arm_prior_m = v; }),
            opt_num("lever_arm_known_m", "sigma about a configured imu.lever_arm_m, m", "m",
                    [](Scenario& s, double v) { s.i0kf.lever_arm_known_m = v; }),
            opt_num("reference_s", "t_r: the vertical channel's Earth frame is fixed by then, s",
                    "s", [](Scenario& s, double v) { s.i0kf.reference_s = v; }),
        }};
}

TableSpec flight_table() {
    return {
        "flight",
        false,
        {
            opt_num("thrust_mps2", "m/s^2", "m/s^2",
                    [](Scenario& s, double v) { s.flight.thrust_mps2 = v; }),
            opt_num("pitch_rate_degps", "deg/s", "deg/s",
                    [](Scenario& s, double v) { s.flight.pitch_rate_radps = deg_to_rad(v); }),
            opt_num("duration_s", "s", "s", [](Scenario& s, double v) { s.flight.duration_s = v; }),
        },
        [](Scenario& s) { s.flight.present = true; }};
}

/// Every table of the contract, in the order the reader walks them.
const std::vector<TableSpec>& schema() {
    static const std::vector<TableSpec> tables = {
        site_table(),       body_table(),   accel_table(),  gyro_table(),    disturbance_table(),
        imu_table(),        timing_table(), earth_table(),  filters_table(), observer_table(),
        dispersion_table(), sway_table(),   kalman_table(), i0kf_table(),    flight_table(),
    };
    return tables;
}

/// A problem found while reading; line 0 = no line (missing keys), sorted after the others.
struct Problem {
    long line = 0;
    long column = 0;
    std::string text;  ///< without the "file:line: " prefix
};

std::string one_line(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    std::replace(s.begin(), s.end(), '\r', ' ');
    std::replace(s.begin(), s.end(), '\t', ' ');
    return s;
}

/// The node as it would be written in TOML, on one line and cut short if long.
std::string show(const toml::node& n) { return show_toml_value(n, 60); }

long line_of(const toml::node& n) { return static_cast<long>(n.source().begin.line); }

std::string join_names(const std::vector<std::string_view>& names) {
    std::string s;
    for (auto n : names) {
        if (!s.empty()) s += ", ";
        s += n;
    }
    return s;
}

/// Levenshtein distance, for "did you mean" on a typo.
std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diag = up;
        }
    }
    return row[b.size()];
}

std::string suggestion(std::string_view word, const std::vector<std::string_view>& names) {
    if (word.size() > kMaxSuggestedKey) return "";
    std::string_view best;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    for (auto n : names) {
        const std::size_t d = edit_distance(word, n);
        if (d < best_d) {
            best_d = d;
            best = n;
        }
    }
    if (best_d <= 2 && best_d < word.size()) return "did you mean '" + std::string(best) + "'? ";
    return "";
}

class Reader {
  public:
    Scenario scenario;
    std::vector<Problem> problems;
    std::map<std::string, long> key_lines;  ///< "table.key" and "table.key[i]" -> line

    void read(const toml::table& root) {
        std::vector<std::string_view> table_names;
        for (const auto& t : schema()) table_names.push_back(t.name);

        for (const auto& [k, node] : root) {
            const std::string name = printable(k.str());
            const auto it = std::find_if(schema().begin(), schema().end(),
                                         [&](const TableSpec& t) { return t.name == name; });
            if (it == schema().end()) {
                if (node.is_table()) {
                    add(node, "unknown table [" + name + "] (" + suggestion(name, table_names) +
                                  "allowed: " + join_names(table_names) + ")");
                } else {
                    add(node, "unknown key '" + name + "' = " + show(node) +
                                  " outside any table (keys belong in the tables " +
                                  join_names(table_names) + ")");
                }
                continue;
            }
            if (!node.is_table()) {
                add(node, "'" + name + "' = " + show(node) + ": must be the table [" + name + "]");
                continue;
            }
            read_table(*it, *node.as_table());
        }
        check_truth(root);
        check_needed_together();
        if (root.contains("site")) check_site();
        if (root.contains("timing")) check_record_length();
        for (const auto& t : schema()) {
            if (!t.required || root.contains(t.name)) continue;
            std::vector<std::string_view> keys;
            if (t.name == "site") keys.push_back("latitude_deg (or geodetic_latitude_deg)");
            for (const auto& f : t.fields) {
                if (f.required) keys.push_back(f.key);
            }
            problems.push_back({0, 0,
                                "missing table [" + std::string(t.name) +
                                    "] (required keys: " + join_names(keys) + ")"});
        }
    }

  private:
    /// Exactly one of the geocentric latitude_deg (the seed's, gravity (1)) and the geodetic
    /// geodetic_latitude_deg (with height_m: WGS-84 normal gravity); the geodetic one gives the
    /// geocentric φ of the frames (φ + μ(φ) = geodetic, (1)) and the site's gravity.
    void check_site() {
        const auto line = [&](const char* k) {
            const auto it = key_lines.find(k);
            return it == key_lines.end() ? 0L : it->second;
        };
        const bool geocentric = key_lines.count("site.latitude_deg") > 0;
        const bool geodetic = key_lines.count("site.geodetic_latitude_deg") > 0;
        if (geocentric && geodetic) {
            problems.push_back({line("site.geodetic_latitude_deg"), 0,
                                "site.latitude_deg and site.geodetic_latitude_deg: give exactly "
                                "one of them (geocentric latitude with gravity (1), or geodetic "
                                "latitude and height_m with WGS-84 normal gravity)"});
            return;
        }
        if (!geocentric && !geodetic) {
            problems.push_back({0, 0,
                                "missing key 'site.latitude_deg' or 'site.geodetic_latitude_deg' "
                                "(geocentric latitude, deg, the seed's; or geodetic latitude, "
                                "deg, with height_m: exactly one)"});
            return;
        }
        if (geocentric) {
            if (key_lines.count("site.height_m") > 0)
                problems.push_back({line("site.height_m"), 0,
                                    "site.height_m = " + shown(scenario.height_m) +
                                        ": needs site.geodetic_latitude_deg (latitude_deg is "
                                        "the seed's geocentric latitude, gravity (1) at sea "
                                        "level has no height)"});
            return;
        }
        const double lat_deg = rad_to_deg(scenario.geodetic_latitude_rad);
        if (!(std::abs(lat_deg) <= 80.0)) {
            problems.push_back({line("site.geodetic_latitude_deg"), 0,
                                "site.geodetic_latitude_deg = " + shown(lat_deg) +
                                    ": must be in [-80, 80] (deg)"});
            return;
        }
        if (!(scenario.height_m >= -500.0 && scenario.height_m <= 9000.0)) {
            problems.push_back({line("site.height_m"), 0,
                                "site.height_m = " + shown(scenario.height_m) +
                                    ": must be in [-500, 9000] (m above the WGS-84 ellipsoid)"});
            return;
        }
        scenario.latitude_rad = geocentric_from_geodetic(scenario.geodetic_latitude_rad,
                                                         scenario.earth.eccentricity_sq);
        scenario.gravity_mps2 =
            wgs84_normal_gravity(scenario.geodetic_latitude_rad, scenario.height_m);
    }

    /// timing.duration_s and average_from_s: required for a simulation; a configuration without
    /// truth may leave them to the log (placeholders of the seed's 600 and 450 s until then).
    void check_record_length() {
        const bool duration = key_lines.count("timing.duration_s") > 0;
        const bool average = key_lines.count("timing.average_from_s") > 0;
        if (scenario.has_truth) {
            if (!duration)
                problems.push_back({0, 0,
                                    "missing key 'timing.duration_s' (whole alignment, s, a "
                                    "whole multiple of t_s)"});
            if (!average)
                problems.push_back({0, 0,
                                    "missing key 'timing.average_from_s' (start of the averaging "
                                    "window (42), s, < duration_s)"});
            return;
        }
        if (!duration) {
            scenario.duration_from_log = true;
            scenario.timing.duration_s = 600.0;
        }
        if (!average) {
            scenario.average_from_log = true;
            scenario.timing.average_from_s = steps_of(0.75 * scenario.timing.duration_s);
        }
    }

    /// The whole steps T in `t` seconds, as seconds (t itself when T is not yet valid).
    double steps_of(double t) const {
        const double step = scenario.timing.step_period_s;
        return step > 0.0 ? std::floor(t / step + 1e-9) * step : t;
    }

    static std::string shown(double v) {
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        return std::string(buf, r.ptr);
    }

    /// Keys with no valid default of their own, needed as soon as the key that switches their
    /// part on is given non-zero: a harmonic sway needs its frequency, a random (wind) sway the
    /// natural frequency and damping of its response (a default of 0 would always be refused).
    void check_needed_together() {
        struct Need {
            const char* when;  ///< a vector key: needed when any element is non-zero
            const char* key;
            const char* what;
        };
        static const Need needs[] = {
            {"sway.amplitude_arcsec", "sway.frequency_hz", "f of the harmonic sway, Hz, > 0"},
            {"sway.random_rms_arcsec", "sway.random_frequency_hz",
             "natural frequency of the wind response, Hz, > 0"},
            {"sway.random_rms_arcsec", "sway.random_damping",
             "damping ratio of the wind response, in (0, 10]"},
        };
        const SwayParams& w = scenario.sway;
        for (const Need& n : needs) {
            if (key_lines.count(n.when) == 0 || key_lines.count(n.key) > 0) continue;
            const Vec3& v =
                std::string(n.when) == "sway.amplitude_arcsec" ? w.amplitude_rad : w.random_rms_rad;
            if ((v.array() == 0.0).all()) continue;
            problems.push_back({key_lines[n.when], 0,
                                "missing key '" + std::string(n.key) + "' (" + n.what +
                                    "): needed with " + n.when + " (it has no default)"});
        }
    }

    /// A truth key: its name, whether the file has it, its "missing key" message.
    struct TruthItem {
        std::string name;
        bool present;
        std::string what;
    };

    std::vector<TruthItem> truth_items() {
        const auto has = [&](const std::string& k) { return key_lines.count(k) > 0; };
        std::vector<TruthItem> items;
        items.push_back({"body.alpha0_arcmin (or body.alpha0_deg)",
                         has("body.alpha0_arcmin") || has("body.alpha0_deg"),
                         "missing key 'body.alpha0_arcmin' or 'body.alpha0_deg' (alpha(0) = "
                         "(alpha_x, alpha_y, alpha_z), 3 numbers, arcmin or deg: exactly one)"});
        for (const auto& t : schema()) {
            if (t.name == "body") continue;
            for (const auto& f : t.fields) {
                if (!f.truth) continue;
                const std::string full = std::string(t.name) + "." + std::string(f.key);
                items.push_back(
                    {full, has(full), "missing key '" + full + "' (" + std::string(f.what) + ")"});
            }
        }
        return items;
    }

    /// The truth keys are all or nothing: all = a simulation scenario, none = a configuration
    /// that only aligns logs (has_truth = false), some = refused, naming the missing ones.
    void check_truth(const toml::table& root) {
        if (key_lines.count("body.alpha0_arcmin") > 0 && key_lines.count("body.alpha0_deg") > 0)
            problems.push_back({key_lines["body.alpha0_deg"], 0,
                                "body.alpha0_deg and body.alpha0_arcmin: give exactly one of "
                                "them, not both (alpha(0) in degrees or in arcmin)"});
        const std::vector<TruthItem> items = truth_items();
        const bool tables = root.contains("body") || root.contains("disturbance");
        std::vector<std::string> present, missing;
        for (const auto& i : items) (i.present ? present : missing).push_back(i.name);
        if (present.empty() && !tables) {
            scenario.has_truth = false;
            for (const char* t : {"sway", "dispersion"})
                if (const toml::node* n = root.get(t))
                    add(*n, "[" + std::string(t) +
                                "] is simulation truth: a configuration without [body], sensor "
                                "errors and [disturbance] only aligns logs and cannot have it");
            return;
        }
        if (!missing.empty()) report_missing_truth(root, items, present, missing);
    }

    /// Some truth keys but not all: each missing one (a whole missing [disturbance] as such, as
    /// a required table is), then the rule naming the given and the missing ones.
    void report_missing_truth(const toml::table& root, const std::vector<TruthItem>& items,
                              const std::vector<std::string>& present,
                              const std::vector<std::string>& missing) {
        if (!root.contains("disturbance"))
            problems.push_back({0, 0,
                                "missing table [disturbance] (required keys: frequency_hz, "
                                "phase_deg)"});
        for (const auto& i : items) {
            if (i.present) continue;
            if (!root.contains("disturbance") && i.name.rfind("disturbance.", 0) == 0) continue;
            problems.push_back({0, 0, i.what});
        }
        const auto join = [](const std::vector<std::string>& v) {
            std::string s;
            for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
            return s;
        };
        problems.push_back(
            {0, 0,
             "the truth keys are all or nothing: " +
                 (present.empty() ? std::string("with [body] or [disturbance] given")
                                  : "with " + join(present) + " given") +
                 " this is a simulation scenario and needs all of them (missing: " + join(missing) +
                 "); a configuration that only aligns logs has none of them"});
    }

    void add(const toml::node& n, std::string text) {
        problems.push_back({line_of(n), 0, std::move(text)});
    }

    void read_table(const TableSpec& spec, const toml::table& table) {
        if (spec.on_present) spec.on_present(scenario);
        std::vector<std::string_view> allowed;
        for (const auto& f : spec.fields) allowed.push_back(f.key);
        std::vector<bool> seen(spec.fields.size(), false);

        for (const auto& [k, node] : table) {
            const std::string key = printable(k.str());
            const std::string full = std::string(spec.name) + "." + key;
            const auto it = std::find_if(spec.fields.begin(), spec.fields.end(),
                                         [&](const Field& f) { return f.key == key; });
            if (it == spec.fields.end()) {
                add(node, "unknown key '" + full + "' (" + suggestion(key, allowed) +
                              "allowed in [" + std::string(spec.name) +
                              "]: " + join_names(allowed) + ")");
                continue;
            }
            seen[static_cast<std::size_t>(it - spec.fields.begin())] = true;
            key_lines[full] = line_of(node);
            read_field(*it, full, node);
        }
        for (std::size_t i = 0; i < spec.fields.size(); ++i) {
            const Field& f = spec.fields[i];
            if (f.required && !seen[i]) {
                problems.push_back({0, 0,
                                    "missing key '" + std::string(spec.name) + "." +
                                        std::string(f.key) + "' (" + std::string(f.what) + ")"});
            }
        }
    }

    /// A finite number from an integer or float node; records the problem otherwise.
    bool number(const toml::node& n, const std::string& key, std::string_view unit, double& out) {
        if (n.is_integer()) {
            out = static_cast<double>(n.as_integer()->get());
            return true;
        }
        if (n.is_floating_point()) {
            out = n.as_floating_point()->get();
            if (std::isfinite(out)) return true;
            add(n, key + " = " + show(n) + ": must be finite (" + std::string(unit) + ")");
            return false;
        }
        add(n, key + " = " + show(n) + ": must be a number (" + std::string(unit) + ")");
        return false;
    }

    void read_field(const Field& f, const std::string& full, const toml::node& node) {
        switch (f.kind) {
            case Kind::Number: {
                double v = 0.0;
                if (number(node, full, f.unit, v)) f.number(scenario, v);
                break;
            }
            case Kind::Node: {
                const std::string wrong = f.node(scenario, node);
                if (!wrong.empty()) add(node, full + " = " + show(node) + ": " + wrong);
                break;
            }
            case Kind::Flag: {
                if (node.is_boolean()) {
                    f.flag(scenario, node.as_boolean()->get());
                } else {
                    add(node, full + " = " + show(node) + ": must be true or false");
                }
                break;
            }
            case Kind::Vector: {
                const toml::array* a = node.as_array();
                if (a == nullptr || a->size() != 3) {
                    add(node, full + " = " + show(node) +
                                  ": must be an array of exactly 3 numbers (" +
                                  std::string(f.unit) + ")");
                    break;
                }
                Vec3 v;
                bool ok = true;
                for (std::size_t i = 0; i < 3; ++i) {
                    const std::string element = full + "[" + std::to_string(i) + "]";
                    key_lines[element] = line_of((*a)[i]);
                    double x = 0.0;
                    ok = number((*a)[i], element, f.unit, x) && ok;
                    v[static_cast<Eigen::Index>(i)] = x;
                }
                if (ok) f.vector(scenario, v);
                break;
            }
        }
    }
};

std::string prefix(const std::string& source, long line, long column = 0) {
    std::string s = source;
    if (line > 0) {
        s += ':';
        s.append(std::to_string(line));
        if (column > 0) {
            s += ':';
            s.append(std::to_string(column));
        }
    }
    s.append(": ");
    return s;
}

[[noreturn]] void throw_problems(const std::string& source, std::vector<Problem> problems) {
    std::stable_sort(problems.begin(), problems.end(), [](const Problem& a, const Problem& b) {
        const long la = a.line > 0 ? a.line : std::numeric_limits<long>::max();
        const long lb = b.line > 0 ? b.line : std::numeric_limits<long>::max();
        return la < lb;
    });
    std::vector<std::string> lines;
    lines.reserve(problems.size());
    for (const auto& p : problems) {
        lines.push_back(one_line(prefix(source, p.line, p.column) + p.text));
    }
    throw InputError(std::move(lines));
}

/// Line `n` (1-based) of `text`, without its end of line ("" past the end).
std::string_view line_at(std::string_view text, long n) {
    std::size_t at = 0;
    for (long i = 1; i < n && at != std::string_view::npos; ++i) {
        at = text.find('\n', at);
        if (at != std::string_view::npos) ++at;
    }
    if (at == std::string_view::npos || at >= text.size()) return {};
    const std::size_t end = text.find('\n', at);
    std::string_view l = text.substr(at, end == std::string_view::npos ? end : end - at);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l;
}

std::string_view trimmed(std::string_view s) {
    const auto b = s.find_first_not_of(" \t");
    if (b == std::string_view::npos) return {};
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

/// A value as written, without a trailing "# comment" (a '#' inside quotes stays).
std::string_view without_comment(std::string_view v) {
    char quote = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
        const char c = v[i];
        if (quote != 0) {
            if (c == '\\' && quote == '"')
                ++i;
            else if (c == quote)
                quote = 0;
        } else if (c == '"' || c == '\'') {
            quote = c;
        } else if (c == '#') {
            return v.substr(0, i);
        }
    }
    return v;
}

/// A TOML syntax error in the reader's terms: the key being defined on (or before) line `n` —
/// its table from the last [header] above it — the value as written, what the key holds, and
/// toml++'s description: "site.azimuth_deg = 45.0.0: not TOML (expected decimal digit ...);
/// expected N, launch azimuth ..., deg".
std::string syntax_problem(std::string_view text, long n, std::string_view description) {
    std::string table, key, value;
    long key_line = 0;
    for (long i = 1; i <= n; ++i) {
        const std::string_view l = trimmed(line_at(text, i));
        if (l.empty() || l[0] == '#') continue;
        if (l[0] == '[') {  // [table] or [[table]]: the name between the brackets
            const auto name_at = l.find_first_not_of('[');  // "[" alone: no name
            std::string_view h = name_at == std::string_view::npos ? "" : l.substr(name_at);
            h = h.substr(0, h.find(']'));
            table = std::string(trimmed(h));
            key.clear();
            key_line = i;
            continue;
        }
        const auto eq = l.find('=');
        if (eq == std::string_view::npos) continue;
        key = std::string(trimmed(l.substr(0, eq)));
        value = std::string(trimmed(without_comment(l.substr(eq + 1))));
        key_line = i;
    }
    std::string what = "not TOML (" + std::string(description) + ")";
    if (key_line == 0) return what;
    if (key.empty()) return "[" + printable(table, 60) + "]: " + what;
    const std::string full = table.empty() ? key : table + "." + key;
    std::string out = printable(full, 80) + " = " + printable(value, 60) + ": " + what;
    for (const auto& t : schema()) {
        if (t.name != table) continue;
        for (const auto& f : t.fields)
            if (f.key == key) out += "; expected " + std::string(f.what);
    }
    return out;
}

/// The line of a validate() key in the file: "t.k[i]" falls back to "t.k"; 0 = not written.
long violation_line(const std::map<std::string, long>& key_lines, const std::string& key) {
    if (auto it = key_lines.find(key); it != key_lines.end()) return it->second;
    if (const auto bracket = key.find('['); bracket != std::string::npos) {
        if (auto it = key_lines.find(key.substr(0, bracket)); it != key_lines.end()) {
            return it->second;
        }
    }
    return 0;
}

/// Which [kalman] noise keys the file wrote (the rest follow assume_data_sheet_noise).
KalmanNoiseWritten kalman_noise_written(const std::map<std::string, long>& key_lines) {
    const auto written = [&](const char* k) { return key_lines.count(k) > 0; };
    KalmanNoiseWritten w;
    w.gyro_arw = written("kalman.gyro_arw_deg_rth");
    w.accel_vrw = written("kalman.accel_vrw_mps_rth");
    w.gyro_bias_instability = written("kalman.gyro_bias_instability_degph");
    w.gyro_bias_correlation = written("kalman.gyro_bias_correlation_s");
    w.accel_bias_instability = written("kalman.accel_bias_instability_mps2");
    w.accel_bias_correlation = written("kalman.accel_bias_correlation_s");
    return w;
}

}  // namespace

std::string scenario_key(std::string_view table, std::string_view key) {
    for (const TableSpec& t : schema())
        if (t.name == table)
            for (const Field& f : t.fields)
                if (f.key == key) return std::string(table) + "." + std::string(key);
    throw std::logic_error("no key " + std::string(table) + "." + std::string(key) +
                           " in the scenario schema");
}

LogCheckThresholds file_log_check_thresholds() {
    LogCheckThresholds th;
    LogCheckNames& n = th.names;
    n.latitude = scenario_key("site", "latitude_deg");
    n.geodetic_latitude = scenario_key("site", "geodetic_latitude_deg");
    n.height = scenario_key("site", "height_m").substr(5);  // "height_m", after the latitude
    n.t1 = scenario_key("timing", "t1_s");
    n.accel_pulse = scenario_key("accel", "quantum_mps");
    n.gyro_pulse = scenario_key("gyro", "quantum_arcsec");
    return th;
}

Scenario parse_scenario(std::string_view toml_text, const std::string& source_name) {
    toml::table root;
    check_toml_limits(toml_text, source_name);
    try {
        root = toml::parse(toml_text, std::string_view(source_name));
    } catch (const toml::parse_error& e) {
        const auto& b = e.source().begin;
        throw InputError(
            one_line(prefix(source_name, static_cast<long>(b.line), static_cast<long>(b.column)) +
                     syntax_problem(toml_text, static_cast<long>(b.line), e.description())));
    }

    Reader reader;
    reader.read(root);
    if (!reader.problems.empty()) throw_problems(source_name, std::move(reader.problems));
    assume_data_sheet_noise(reader.scenario, kalman_noise_written(reader.key_lines));

    const std::vector<Violation> violations =
        attribute_defaults(validate(reader.scenario), reader.key_lines, reader.scenario);
    if (!violations.empty()) {
        std::vector<Problem> problems;
        const bool alpha_deg = reader.key_lines.count("body.alpha0_deg") > 0;
        for (const auto& v : violations) {
            std::string key = v.key;
            std::string shown_value = v.value;
            if (alpha_deg && key.rfind("body.alpha0_arcmin", 0) == 0) {
                // validate() speaks arcmin; the file said degrees
                key = "body.alpha0_deg" + key.substr(std::string("body.alpha0_arcmin").size());
                char buf[64];
                std::snprintf(buf, sizeof buf, "%.12g",
                              std::strtod(v.value.c_str(), nullptr) / 60.0);
                shown_value = std::string(buf) + " deg = " + v.value + " arcmin";
            }
            const long line = violation_line(reader.key_lines, key);
            const std::string value = line > 0 ? shown_value : shown_value + " (default)";
            problems.push_back({line, 0, key + " = " + value + ": " + v.allowed});
        }
        throw_problems(source_name, std::move(problems));
    }
    return reader.scenario;
}

void require_truth(const Scenario& s, const std::string& file, const std::string& command) {
    if (s.has_truth) return;
    throw InputError(file +
                     ": a configuration without truth ([body], sensor errors, "
                     "[disturbance]) cannot " +
                     command +
                     ": it only aligns recorded logs (sinsalign align FILE --data LOG); give the "
                     "truth keys for a simulation scenario (docs/scenario.md)");
}

Scenario load_scenario(const std::string& path) {
    return parse_scenario(read_scenario_text(path), path);
}

}  // namespace sinsalign::io
