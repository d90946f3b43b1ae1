// Timing helpers and the physics envelope of a scenario (docs/scenario.md lists every bound and
// its reason). validate() compares in the struct's SI/radian units against limits converted with
// the same functions the reader uses, so a value on a boundary is judged exactly; it reports the
// values back in the file's units.
#include "sinsalign/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "sinsalign/core/units.hpp"

namespace sinsalign {

namespace {

/// Relative tolerance of "a whole multiple" (floating-point step sizes such as 0.05/0.001).
constexpr double kWholeTol = 1e-9;
/// Largest number of T1 ticks a run may have (11.6 days at 1 kHz): keeps ratio() (an int) and
/// ticks_*() far from overflow.
constexpr double kMaxTicks = 1e9;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double v) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.12g", v);
    return buf;
}

/// Is x / unit a whole number n >= 1 within the relative tolerance?
bool whole_multiple(double x, double unit) {
    if (!(x > 0.0) || !(unit > 0.0) || !std::isfinite(x) || !std::isfinite(unit)) return false;
    const double r = x / unit;
    if (!std::isfinite(r) || r > kMaxTicks) return false;
    const double n = std::round(r);
    return n >= 1.0 && std::abs(r - n) <= kWholeTol * r;
}

/// Collects violations. Each check takes the SI value, the factor that turns it back into the
/// file's units (value_file = value_si * to_file) and the limits in SI.
class Checker {
  public:
    std::vector<Violation> out;

    void fail(const std::string& key, double file_value, const std::string& allowed) {
        out.push_back({key, num(file_value), allowed});
    }

    /// Finite; returns false (and records) when not.
    bool finite(const std::string& key, double v, double to_file, const char* unit) {
        if (std::isfinite(v)) return true;
        fail(key, v * to_file, std::string("must be finite (") + unit + ")");
        return false;
    }

    /// lo < v < hi, or lo <= v / v <= hi per the flags. Any bound may be infinite.
    void range(const std::string& key, double v, double to_file, const char* unit, double lo,
               bool lo_closed, double hi, bool hi_closed, const std::string& why = "") {
        if (!finite(key, v, to_file, unit)) return;
        const bool lo_ok = std::isinf(lo) || (lo_closed ? v >= lo : v > lo);
        const bool hi_ok = std::isinf(hi) || (hi_closed ? v <= hi : v < hi);
        if (lo_ok && hi_ok) return;
        std::string allowed = "must be ";
        if (!std::isinf(lo) && !std::isinf(hi)) {
            allowed += std::string("in ") + (lo_closed ? "[" : "(") + num(lo * to_file) + ", " +
                       num(hi * to_file) + (hi_closed ? "]" : ")");
        } else if (!std::isinf(lo)) {
            allowed += std::string(lo_closed ? ">= " : "> ") + num(lo * to_file);
        } else {
            allowed += std::string(hi_closed ? "<= " : "< ") + num(hi * to_file);
        }
        allowed += std::string(" (") + unit + ")";
        if (!why.empty()) allowed += ": " + why;
        fail(key, v * to_file, allowed);
    }

    /// |v| < limit (or <= when closed), reported as an interval.
    void abs_below(const std::string& key, double v, double to_file, const char* unit, double limit,
                   bool closed, const std::string& why = "") {
        range(key, v, to_file, unit, -limit, closed, limit, closed, why);
    }

    void positive(const std::string& key, double v, double to_file, const char* unit) {
        range(key, v, to_file, unit, 0.0, false, kInf, false);
    }
    void nonnegative(const std::string& key, double v, double to_file, const char* unit) {
        range(key, v, to_file, unit, 0.0, true, kInf, false);
    }
};

std::string idx(const std::string& key, int i) { return key + "[" + std::to_string(i) + "]"; }

using namespace units;
constexpr double to_deg = 1.0 / kRadPerDeg;
constexpr double to_arcmin = 1.0 / kRadPerArcmin;
constexpr double to_arcsec = 1.0 / kRadPerArcsec;
constexpr double to_degph = 1.0 / kRadpsPerDegph;

/// Largest pulse count a run may reach: counts are int64 and readings count × weight are
/// doubles, so a count must stay exact in a double (2^53) over the whole run.
constexpr double kMaxCount = 9007199254740992.0;  // 2^53

// --- [site] (1)
void check_site(Checker& c, const Scenario& s) {
    c.abs_below("site.latitude_deg", s.latitude_rad, to_deg, "deg", deg_to_rad(80.0), true,
                "the gyrocompass needs the horizontal Earth rate Omega cos(phi+mu) >> drift, and "
                "at the pole the azimuth is undefined");
    c.finite("site.azimuth_deg", s.azimuth_rad, to_deg, "deg");
}

// --- [body] (2)
void check_body(Checker& c, const Scenario& s) {
    const char* alpha_key = "body.alpha0_arcmin";
    c.abs_below(idx(alpha_key, 0), s.alpha0_rad.x(), to_arcmin, "arcmin", arcmin_to_rad(4800.0),
                false, "alpha_x within 80 deg: y1 must point above the horizon for (17)");
    c.abs_below(idx(alpha_key, 1), s.alpha0_rad.y(), to_arcmin, "arcmin", arcmin_to_rad(10800.0),
                true, "alpha_y within 180 deg");
    c.abs_below(idx(alpha_key, 2), s.alpha0_rad.z(), to_arcmin, "arcmin", arcmin_to_rad(4800.0),
                false, "alpha_z within 80 deg: y1 must point above the horizon for (17)");
}

/// The pulse count of one channel stays exact for the whole run: the largest cumulative value
/// (the largest possible rate times the duration plus the disturbance's swing) over the
/// smallest true pulse weight must be below 2^53.
void check_count_range(Checker& c, const char* key, double quantum, double to_file,
                       const char* unit, double rate_bound, double amplitude, double f_hz,
                       double duration_s, double scale_error) {
    if (!(quantum > 0.0) || !std::isfinite(quantum) || !std::isfinite(duration_s)) return;
    const double swing =
        f_hz > 0.0 ? 2.0 * amplitude / (2.0 * 3.141592653589793 * f_hz) : amplitude * duration_s;
    const double reach = rate_bound * duration_s + swing;
    const double weight = quantum * (1.0 - std::abs(scale_error));
    const double count = reach / weight;
    if (std::isfinite(count) && count < kMaxCount) return;
    c.fail(key, quantum * to_file,
           std::string("too small for this run: the count would reach ") + num(count) +
               " pulses, must stay below 2^53 = " + num(kMaxCount) +
               " (largest rate x duration + disturbance swing, over the pulse weight; " + unit +
               ")");
}

// --- [accel], [gyro] (2), (3), (5)
void check_sensors(Checker& c, const Scenario& s) {
    for (int i = 0; i < 3; ++i) {
        c.abs_below(idx("accel.bias_mps2", i), s.accel.bias[i], 1.0, "m/s^2", 0.5, false);
        c.abs_below(idx("accel.scale_error", i), s.accel.scale_error[i], 1.0, "1", 0.1, false);
        c.range(idx("accel.disturbance_mps2", i), s.accel.disturbance[i], 1.0, "m/s^2", 0.0, true,
                1000.0, true);
        c.abs_below(idx("gyro.drift_degph", i), s.gyro.bias[i], to_degph, "deg/h",
                    degph_to_radps(100.0), false);
        c.abs_below(idx("gyro.scale_error", i), s.gyro.scale_error[i], 1.0, "1", 0.1, false);
        c.range(idx("gyro.disturbance_degph", i), s.gyro.disturbance[i], to_degph, "deg/h", 0.0,
                true, degph_to_radps(1e7), true);
    }
    c.range("accel.quantum_mps", s.pulses.accel_mps, 1.0, "m/s", 0.0, false, 1.0, false);
    c.range("gyro.quantum_arcsec", s.pulses.gyro_rad, to_arcsec, "arcsec", 0.0, false,
            arcsec_to_rad(100.0), false);
}

/// Every count of the run fits (check_count_range), for sane sensor values and timing.
void check_counts(Checker& c, const Scenario& s) {
    const std::size_t before = c.out.size();
    const double g_max = 2.0 * s.earth.g_equator_mps2;  // with the centripetal term and beta
    for (int i = 0; i < 3; ++i) {
        check_count_range(c, "accel.quantum_mps", s.pulses.accel_mps, 1.0, "m/s",
                          g_max + std::abs(s.accel.bias[i]), s.accel.disturbance[i],
                          s.disturbance_frequency_hz, s.timing.duration_s, s.accel.scale_error[i]);
        check_count_range(c, "gyro.quantum_arcsec", s.pulses.gyro_rad, to_arcsec, "arcsec",
                          s.earth.omega_radps + std::abs(s.gyro.bias[i]), s.gyro.disturbance[i],
                          s.disturbance_frequency_hz, s.timing.duration_s, s.gyro.scale_error[i]);
        if (c.out.size() != before) return;
    }
}

// --- random errors (docs/montecarlo.md)
void check_random(Checker& c, const RandomErrors& r) {
    const double to_deg_rth = 1.0 / deg_rth_to_rad_rts(1.0);  // rad/√s -> °/√h
    const double to_mps_rth = 1.0 / mps_rth_to_mps_rts(1.0);  // (m/s)/√s -> (m/s)/√h
    c.range("accel.vrw_mps_rth", r.accel_vrw_mpsprs, to_mps_rth, "m/s/sqrt(h)", 0.0, true,
            mps_rth_to_mps_rts(100.0), true);
    c.range("accel.bias_instability_mps2", r.accel_bias_instability_mps2, 1.0, "m/s^2", 0.0, true,
            0.5, true);
    c.range("gyro.arw_deg_rth", r.gyro_arw_radprs, to_deg_rth, "deg/sqrt(h)", 0.0, true,
            deg_rth_to_rad_rts(100.0), true);
    c.range("gyro.bias_instability_degph", r.gyro_bias_instability_radps, to_degph, "deg/h", 0.0,
            true, degph_to_radps(100.0), true);
    if (r.accel_bias_instability_mps2 > 0.0) {
        c.range("accel.bias_correlation_s", r.accel_bias_correlation_s, 1.0, "s", 0.0, false, 1e9,
                true);
    } else {
        c.nonnegative("accel.bias_correlation_s", r.accel_bias_correlation_s, 1.0, "s");
    }
    if (r.gyro_bias_instability_radps > 0.0) {
        c.range("gyro.bias_correlation_s", r.gyro_bias_correlation_s, 1.0, "s", 0.0, false, 1e9,
                true);
    } else {
        c.nonnegative("gyro.bias_correlation_s", r.gyro_bias_correlation_s, 1.0, "s");
    }
}

// --- [disturbance] (3)
void check_disturbance(Checker& c, const Scenario& s) {
    c.range("disturbance.frequency_hz", s.disturbance_frequency_hz, 1.0, "Hz", 0.0, true, 1e6,
            true);
    for (int i = 0; i < 3; ++i) {
        c.abs_below(idx("disturbance.phase_deg", i), s.disturbance_phase_rad[i], to_deg, "deg",
                    deg_to_rad(1e6), true);
    }
}

// --- [sway] (docs/sway.md)
void check_sway(Checker& c, const SwayParams& w, const Timing& t) {
    for (int i = 0; i < 3; ++i) {
        c.range(idx("sway.amplitude_arcsec", i), w.amplitude_rad[i], to_arcsec, "arcsec", 0.0, true,
                arcsec_to_rad(3600.0), true, "a small rotation, at most 1 deg");
        c.abs_below(idx("sway.phase_deg", i), w.phase_rad[i], to_deg, "deg", deg_to_rad(1e6), true);
        c.abs_below(idx("sway.lever_arm_m", i), w.lever_arm_m[i], 1.0, "m", 100.0, true);
        c.range(idx("sway.random_rms_arcsec", i), w.random_rms_rad[i], to_arcsec, "arcsec", 0.0,
                true, arcsec_to_rad(3600.0), true, "a small rotation, at most 1 deg");
    }
    const double nyquist = t.sample_period_s > 0.0 ? 0.5 / t.sample_period_s : 1e6;
    if ((w.amplitude_rad.array() != 0.0).any()) {
        c.range("sway.frequency_hz", w.frequency_hz, 1.0, "Hz", 0.0, false, 0.1 * nyquist, true,
                "the sway must be slow against T1 for its pulses");
    } else {
        c.nonnegative("sway.frequency_hz", w.frequency_hz, 1.0, "Hz");
    }
    if ((w.random_rms_rad.array() != 0.0).any()) {
        c.range("sway.random_frequency_hz", w.random_frequency_hz, 1.0, "Hz", 0.0, false,
                0.1 * nyquist, true, "the sway must be slow against T1 for its pulses");
        c.range("sway.random_damping", w.random_damping, 1.0, "1", 0.0, false, 10.0, true);
    } else {
        c.nonnegative("sway.random_frequency_hz", w.random_frequency_hz, 1.0, "Hz");
        c.nonnegative("sway.random_damping", w.random_damping, 1.0, "1");
    }
}

// --- [timing]; returns whether the averaging window is usable
bool check_timing(Checker& c, const Timing& t, bool& t1_ok, bool& t_ok) {
    c.positive("timing.t1_s", t.sample_period_s, 1.0, "s");
    c.positive("timing.t_s", t.step_period_s, 1.0, "s");
    c.positive("timing.duration_s", t.duration_s, 1.0, "s");
    t1_ok = std::isfinite(t.sample_period_s) && t.sample_period_s > 0.0;
    t_ok = std::isfinite(t.step_period_s) && t.step_period_s > 0.0;
    const bool dur_ok = std::isfinite(t.duration_s) && t.duration_s > 0.0;
    if (t1_ok && t_ok && !whole_multiple(t.step_period_s, t.sample_period_s)) {
        c.fail(
            "timing.t_s", t.step_period_s,
            "must be a whole multiple (>= 1) of timing.t1_s = " + num(t.sample_period_s) + " (s)");
        t_ok = false;  // the checks below against T would only repeat this one
    }
    bool steps_ok = t_ok && dur_ok;  // duration_s is a whole number of T steps
    if (t1_ok && dur_ok && t.duration_s / t.sample_period_s > kMaxTicks) {
        c.fail("timing.duration_s", t.duration_s,
               "must be at most " + num(kMaxTicks) +
                   " ticks of timing.t1_s = " + num(t.sample_period_s));
        steps_ok = false;
    }
    if (steps_ok && !whole_multiple(t.duration_s, t.step_period_s)) {
        c.fail("timing.duration_s", t.duration_s,
               "must be a whole multiple of timing.t_s = " + num(t.step_period_s) + " (s)");
        steps_ok = false;
    }
    if (!c.finite("timing.average_from_s", t.average_from_s, 1.0, "s")) return false;
    if (t.average_from_s < 0.0 || (dur_ok && t.average_from_s >= t.duration_s)) {
        c.fail("timing.average_from_s", t.average_from_s,
               "must be in [0, timing.duration_s = " + num(t.duration_s) + ") (s)");
        return false;
    }
    if (!steps_ok) return false;
    if (!whole_multiple(t.duration_s - t.average_from_s, t.step_period_s)) {
        c.fail("timing.average_from_s", t.average_from_s,
               "the averaging window [average_from_s, duration_s = " + num(t.duration_s) +
                   ") must be a whole number (>= 1) of T = " + num(t.step_period_s) +
                   " s steps (42)");
        return false;
    }
    return true;
}

// --- [filters] (6)-(7), (9)-(10), (40)-(41)
void check_filters(Checker& c, const FilterDesign& f, const Timing& t, bool t1_ok, bool t_ok) {
    const auto filter = [&](const std::string& name, const ChebyshevParams& p, double step,
                            const char* step_key, bool step_ok) {
        if (step_ok) {
            c.range("filters." + name + "_edge_hz", p.edge_hz, 1.0, "Hz", 0.0, false, 0.5 / step,
                    false,
                    std::string("below the Nyquist frequency of ") + step_key + " = " + num(step) +
                        " s");
        } else {
            c.positive("filters." + name + "_edge_hz", p.edge_hz, 1.0, "Hz");
        }
        c.range("filters." + name + "_ripple_db", p.ripple_db, 1.0, "dB", 0.001, true, 3.0, true);
    };
    filter("t1", f.t1, t.sample_period_s, "timing.t1_s", t1_ok);
    filter("t", f.t, t.step_period_s, "timing.t_s", t_ok);
    filter("chi", f.chi, t.step_period_s, "timing.t_s", t_ok);
}

// --- [observer] (30)-(38). Bandwidths at most 1/(10 T): the loops are stepped by Euler at T.
void check_observer(Checker& c, const ObserverDesign& o, const Timing& t, bool t_ok, bool avg_ok) {
    const double w_max = t_ok ? 0.1 / t.step_period_s : kInf;
    const std::string why =
        t_ok ? "at most 0.1/T = " + num(w_max) + " rad/s: the loops are stepped once per T (Euler)"
             : "";
    const auto bandwidth = [&](const char* key, double v) {
        c.range(key, v, 1.0, "rad/s", 0.0, false, w_max, true, why);
    };
    bandwidth("observer.leveling_bandwidth_radps", o.leveling_bandwidth_radps);
    bandwidth("observer.vertical_bandwidth_radps", o.vertical_bandwidth_radps);
    c.range("observer.vertical_damping", o.vertical_damping, 1.0, "1", 0.0, false, 3.0, true);
    bandwidth("observer.azimuth_bandwidth_radps", o.azimuth_bandwidth_radps);
    c.range("observer.azimuth_damping", o.azimuth_damping, 1.0, "1", 0.0, false, 3.0, true);
    bandwidth("observer.drift_bandwidth_radps", o.drift_bandwidth_radps);
    c.range("observer.drift_damping", o.drift_damping, 1.0, "1", 0.0, false, 3.0, true);

    if (!o.start_s && std::isfinite(t.average_from_s) && !(t.average_from_s > 0.0)) {
        c.fail("timing.average_from_s", t.average_from_s,
               "must be > 0 (s) while observer.start_s is not set: the method's start follows "
               "from it (40 % of average_from_s for a short run); set observer.start_s or move "
               "the averaging window");
        return;
    }
    const ResolvedTimeLine r = resolve_time_line(o, t);
    const bool filter_ok = c.finite("observer.filter_start_s", r.filter_start_s, 1.0, "s");
    const bool coarse_ok = c.finite("observer.coarse_from_s", r.coarse_from_s, 1.0, "s");
    const bool start_ok = c.finite("observer.start_s", r.start_s, 1.0, "s");
    if (coarse_ok && r.coarse_from_s < 0.0) {
        c.fail("observer.coarse_from_s", r.coarse_from_s, "must be >= 0 (s)");
    }
    if (coarse_ok && start_ok && !(r.coarse_from_s < r.start_s)) {
        c.fail("observer.coarse_from_s", r.coarse_from_s,
               "must be < observer.start_s = " + num(r.start_s) + " (s)");
    }
    if (start_ok && avg_ok && !(r.start_s < t.average_from_s)) {
        c.fail("observer.start_s", r.start_s,
               "must be < timing.average_from_s = " + num(t.average_from_s) + " (s)");
    }
    if (filter_ok && r.filter_start_s < 0.0) {
        c.fail("observer.filter_start_s", r.filter_start_s, "must be >= 0 (s)");
    } else if (filter_ok && start_ok && !(r.filter_start_s < r.start_s)) {
        c.fail("observer.filter_start_s", r.filter_start_s,
               "must be < observer.start_s = " + num(r.start_s) + " (s)");
    }
}

// --- [kalman] (docs/methods.md)
void check_kalman(Checker& c, const KalmanDesign& k) {
    const double to_deg_rth = 1.0 / deg_rth_to_rad_rts(1.0);
    const double to_mps_rth = 1.0 / mps_rth_to_mps_rts(1.0);
    c.range("kalman.gyro_arw_deg_rth", k.gyro_arw_radprs, to_deg_rth, "deg/sqrt(h)", 0.0, true,
            deg_rth_to_rad_rts(100.0), true);
    c.range("kalman.accel_vrw_mps_rth", k.accel_vrw_mpsprs, to_mps_rth, "m/s/sqrt(h)", 0.0, true,
            mps_rth_to_mps_rts(100.0), true);
    c.range("kalman.gyro_bias_instability_degph", k.gyro_bias_instability_radps, to_degph, "deg/h",
            0.0, true, degph_to_radps(100.0), true);
    c.range("kalman.accel_bias_instability_mps2", k.accel_bias_instability_mps2, 1.0, "m/s^2", 0.0,
            true, 0.5, true);
    if (k.gyro_bias_instability_radps > 0.0) {
        c.range("kalman.gyro_bias_correlation_s", k.gyro_bias_correlation_s, 1.0, "s", 0.0, false,
                1e9, true);
    } else {
        c.range("kalman.gyro_bias_correlation_s", k.gyro_bias_correlation_s, 1.0, "s", 0.0, true,
                1e9, true);
    }
    if (k.accel_bias_instability_mps2 > 0.0) {
        c.range("kalman.accel_bias_correlation_s", k.accel_bias_correlation_s, 1.0, "s", 0.0, false,
                1e9, true);
    } else {
        c.range("kalman.accel_bias_correlation_s", k.accel_bias_correlation_s, 1.0, "s", 0.0, true,
                1e9, true);
    }
    c.range("kalman.disturbance_gyro_degph", k.disturbance_gyro_radps, to_degph, "deg/h", 0.0,
            false, degph_to_radps(1e7), true);
    c.range("kalman.disturbance_accel_mps2", k.disturbance_accel_mps2, 1.0, "m/s^2", 0.0, false,
            1000.0, true);
    c.range("kalman.disturbance_min_frequency_hz", k.disturbance_min_frequency_hz, 1.0, "Hz", 0.001,
            true, 1000.0, true);
}

// --- [i0kf] (docs/methods.md, "i0kf")
void check_i0kf(Checker& c, const I0KfDesign& d) {
    c.range("i0kf.disturbance_accel_mps2", d.disturbance_accel_mps2, 1.0, "m/s^2", 0.0, false,
            1000.0, true);
    c.range("i0kf.disturbance_min_frequency_hz", d.disturbance_min_frequency_hz, 1.0, "Hz", 0.001,
            true, 1000.0, true);
    c.range("i0kf.disturbance_damping", d.disturbance_damping, 1.0, "1", 0.0, false, 2.0, true);
    c.range("i0kf.sway_velocity_mps", d.sway_velocity_mps, 1.0, "m/s", 0.0, false, 10.0, true);
    c.range("i0kf.sway_frequency_hz", d.sway_frequency_hz, 1.0, "Hz", 0.01, true, 100.0, true);
    c.range("i0kf.sway_angle_arcsec", d.sway_angle_rad, to_arcsec, "arcsec", 0.0, false,
            arcsec_to_rad(36000.0), true);
    c.range("i0kf.lever_arm_prior_m", d.lever_arm_prior_m, 1.0, "m", 0.0, false, 1000.0, true);
    c.range("i0kf.lever_arm_known_m", d.lever_arm_known_m, 1.0, "m", 0.0, false, 10.0, true);
    c.range("i0kf.reference_s", d.reference_s, 1.0, "s", 0.0, false, 1e6, true);
}

// --- [dispersion]
/// A spread around a nominal value that must stay inside |value| < limit: at most
/// (limit − |nominal|) / 5 (a 5-sigma draw stays inside; Monte Carlo validates every run's draw
/// too, dispersion.hpp) and at most `cap`.
void check_spread(Checker& c, const std::string& key, double sigma, double nominal, double limit,
                  double cap, double to_file, const char* unit, const std::string& nominal_key) {
    const double room = (limit - std::abs(nominal)) / 5.0;
    const double hi = std::max(0.0, std::min(cap, room));
    const std::string why =
        room < cap ? "a 5-sigma draw around " + nominal_key + " = " + num(nominal * to_file) +
                         " must stay inside |.| < " + num(limit * to_file)
                   : "a 5-sigma draw must stay inside |.| < " + num(limit * to_file);
    c.range(key, sigma, to_file, unit, 0.0, true, hi, true, why);
}

void check_dispersion(Checker& c, const Scenario& s) {
    const Dispersion& d = s.dispersion;
    for (int i = 0; i < 3; ++i) {
        check_spread(c, idx("dispersion.accel_bias_sigma_mps2", i), d.accel_bias_sigma_mps2[i],
                     s.accel.bias[i], 0.5, 0.1, 1.0, "m/s^2", idx("accel.bias_mps2", i));
        check_spread(c, idx("dispersion.gyro_drift_sigma_degph", i), d.gyro_drift_sigma_radps[i],
                     s.gyro.bias[i], degph_to_radps(100.0), degph_to_radps(20.0), to_degph, "deg/h",
                     idx("gyro.drift_degph", i));
        check_spread(c, idx("dispersion.accel_scale_sigma", i), d.accel_scale_sigma[i],
                     s.accel.scale_error[i], 0.1, 0.02, 1.0, "1", idx("accel.scale_error", i));
        check_spread(c, idx("dispersion.gyro_scale_sigma", i), d.gyro_scale_sigma[i],
                     s.gyro.scale_error[i], 0.1, 0.02, 1.0, "1", idx("gyro.scale_error", i));
    }
    // alpha_x and alpha_z within 80 deg (check_body); alpha_y wraps around
    for (int i : {0, 2})
        check_spread(c, idx("dispersion.alpha0_sigma_arcmin", i), d.alpha0_sigma_rad[i],
                     s.alpha0_rad[i], arcmin_to_rad(4800.0), arcmin_to_rad(600.0), to_arcmin,
                     "arcmin", idx("body.alpha0_arcmin", i));
    c.range(idx("dispersion.alpha0_sigma_arcmin", 1), d.alpha0_sigma_rad[1], to_arcmin, "arcmin",
            0.0, true, arcmin_to_rad(600.0), true);
}

// --- [earth] (1): near the Earth's own values, so every derived quantity stays finite and the
// gyrocompass has an Earth rate to find.
void check_earth(Checker& c, const EarthConstants& e) {
    c.range("earth.g_equator_mps2", e.g_equator_mps2, 1.0, "m/s^2", 1.0, true, 100.0, true);
    c.range("earth.gravity_beta", e.gravity_beta, 1.0, "1", 0.0, true, 0.1, false);
    c.range("earth.omega_radps", e.omega_radps, 1.0, "rad/s", 1e-6, true, 1e-3, true);
    c.range("earth.eccentricity_sq", e.eccentricity_sq, 1.0, "1", 0.0, true, 0.1, true);
    c.range("earth.semi_major_axis_m", e.semi_major_axis_m, 1.0, "m", 1e5, true, 1e8, true);
}

// --- [flight] (section 6)
void check_flight(Checker& c, const Flight& f, const Timing& t, bool t1_ok) {
    if (!f.present) return;
    c.abs_below("flight.thrust_mps2", f.thrust_mps2, 1.0, "m/s^2", 1000.0, false);
    c.abs_below("flight.pitch_rate_degps", f.pitch_rate_radps, to_deg, "deg/s", deg_to_rad(100.0),
                true);
    if (c.finite("flight.duration_s", f.duration_s, 1.0, "s")) {
        if (!(f.duration_s > 0.0) || f.duration_s > 3600.0) {
            c.fail("flight.duration_s", f.duration_s, "must be in (0, 3600] (s)");
        } else if (t1_ok && !whole_multiple(f.duration_s, t.sample_period_s)) {
            c.fail("flight.duration_s", f.duration_s,
                   "must be a whole multiple of timing.t1_s = " + num(t.sample_period_s) + " (s)");
        }
    }
}

}  // namespace

void assume_data_sheet_noise(Scenario& s, const KalmanNoiseWritten& written) noexcept {
    KalmanDesign& k = s.kalman;
    const RandomErrors& r = s.random;
    if (!written.gyro_arw) k.gyro_arw_radprs = r.gyro_arw_radprs;
    if (!written.accel_vrw) k.accel_vrw_mpsprs = r.accel_vrw_mpsprs;
    if (!written.gyro_bias_instability)
        k.gyro_bias_instability_radps = r.gyro_bias_instability_radps;
    if (!written.gyro_bias_correlation) k.gyro_bias_correlation_s = r.gyro_bias_correlation_s;
    if (!written.accel_bias_instability)
        k.accel_bias_instability_mps2 = r.accel_bias_instability_mps2;
    if (!written.accel_bias_correlation) k.accel_bias_correlation_s = r.accel_bias_correlation_s;
}

std::vector<Violation> validate(const Scenario& s) {
    Checker c;
    check_site(c, s);
    if (const int det = s.imu.determinant(); det != 1) {
        std::string v = "[";
        for (int i = 0; i < 3; ++i) {
            const auto k = static_cast<std::size_t>(i);
            v += std::string(i ? ", " : "") + "\"" + (s.imu.sign[k] < 0 ? "-" : "") +
                 (s.imu.axis[k] >= 0 && s.imu.axis[k] <= 2 ? "xyz"[s.imu.axis[k]] : '?') + "\"";
        }
        c.out.push_back({"imu.axes", v + "]",
                         det == 0 ? "must name each IMU axis x, y, z exactly once"
                                  : "must be a rotation (right-handed): this mapping is a "
                                    "reflection (determinant -1); flip the sign of one axis"});
    }
    if (s.lever_arm_known)  // [imu] lever_arm_m: the installation's lever arm (estimator side)
        for (int i = 0; i < 3; ++i)
            c.abs_below(idx("imu.lever_arm_m", i), s.lever_arm_m[i], 1.0, "m", 100.0, true);
    if (s.has_truth) {
        check_body(c, s);
        check_sensors(c, s);
        check_random(c, s.random);
        check_disturbance(c, s);
        check_sway(c, s.sway, s.timing);
    } else {
        c.range("accel.quantum_mps", s.pulses.accel_mps, 1.0, "m/s", 0.0, false, 1.0, false);
        c.range("gyro.quantum_arcsec", s.pulses.gyro_rad, to_arcsec, "arcsec", 0.0, false,
                arcsec_to_rad(100.0), false);
    }
    bool t1_ok = false, t_ok = false;
    const bool avg_ok = check_timing(c, s.timing, t1_ok, t_ok);
    check_filters(c, s.filters, s.timing, t1_ok, t_ok);
    check_observer(c, s.observer, s.timing, t_ok, avg_ok);
    check_kalman(c, s.kalman);
    check_i0kf(c, s.i0kf);
    if (s.has_truth) check_dispersion(c, s);
    check_earth(c, s.earth);
    check_flight(c, s.flight, s.timing, t1_ok);
    if (s.has_truth && c.out.empty()) check_counts(c, s);  // the bound needs sane values
    return c.out;
}

}  // namespace sinsalign
