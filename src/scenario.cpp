// Timing helpers and the physics envelope of a scenario (docs/scenario.md lists every bound and
// its reason). validate() compares in the struct's SI/radian units against limits converted with
// the same functions the reader uses, so a value on a boundary is judged exactly; it reports the
// values back in the file's units.
#include "sinsalign/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "sinsalign/units.hpp"

namespace sinsalign {

int Timing::ratio() const { return static_cast<int>(std::lround(t_s / t1_s)); }
long Timing::ticks_t1() const { return std::lround(duration_s / t1_s); }
long Timing::ticks_t() const { return std::lround(duration_s / t_s); }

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

}  // namespace

std::vector<Violation> validate(const Scenario& s) {
    using namespace units;
    Checker c;
    const double to_deg = 1.0 / kRadPerDeg;
    const double to_arcmin = 1.0 / kRadPerArcmin;
    const double to_arcsec = 1.0 / kRadPerArcsec;
    const double to_degph = 1.0 / kRadpsPerDegph;
    const double to_deg_rth = 1.0 / deg_rth_to_rad_rts(1.0);  // rad/√s -> °/√h
    const double to_mps_rth = 1.0 / mps_rth_to_mps_rts(1.0);  // (m/s)/√s -> (m/s)/√h

    // --- [site] (1)
    c.abs_below("site.latitude_deg", s.latitude_rad, to_deg, "deg", deg_to_rad(80.0), true,
                "the gyrocompass needs the horizontal Earth rate Omega cos(phi+mu) >> drift, and "
                "at the pole the azimuth is undefined");
    c.finite("site.azimuth_deg", s.azimuth_rad, to_deg, "deg");

    // --- [body] (2)
    const char* alpha_key = "body.alpha0_arcmin";
    c.abs_below(idx(alpha_key, 0), s.alpha0_rad.x(), to_arcmin, "arcmin", arcmin_to_rad(4800.0),
                false, "alpha_x within 80 deg: y1 must point above the horizon for (17)");
    c.abs_below(idx(alpha_key, 1), s.alpha0_rad.y(), to_arcmin, "arcmin", arcmin_to_rad(10800.0),
                true, "alpha_y within 180 deg");
    c.abs_below(idx(alpha_key, 2), s.alpha0_rad.z(), to_arcmin, "arcmin", arcmin_to_rad(4800.0),
                false, "alpha_z within 80 deg: y1 must point above the horizon for (17)");

    // --- [accel], [gyro] (2), (3), (5)
    for (int i = 0; i < 3; ++i) {
        c.abs_below(idx("accel.bias_mps2", i), s.accel.bias[i], 1.0, "m/s^2", 0.5, false);
        c.abs_below(idx("accel.scale_error", i), s.accel.scale_error[i], 1.0, "1", 0.1, false);
        c.nonnegative(idx("accel.disturbance_mps2", i), s.accel.disturbance[i], 1.0, "m/s^2");
        c.abs_below(idx("gyro.drift_degph", i), s.gyro.bias[i], to_degph, "deg/h",
                    degph_to_radps(100.0), false);
        c.abs_below(idx("gyro.scale_error", i), s.gyro.scale_error[i], 1.0, "1", 0.1, false);
        c.nonnegative(idx("gyro.disturbance_degph", i), s.gyro.disturbance[i], to_degph, "deg/h");
    }
    c.range("accel.quantum_mps", s.accel.quantum, 1.0, "m/s", 0.0, false, 1.0, false);
    c.range("gyro.quantum_arcsec", s.gyro.quantum, to_arcsec, "arcsec", 0.0, false,
            arcsec_to_rad(100.0), false);

    // --- random errors (issue 6)
    const RandomErrors& r = s.random;
    c.nonnegative("accel.vrw_mps_rth", r.accel_vrw_mpsprs, to_mps_rth, "m/s/sqrt(h)");
    c.nonnegative("accel.bias_instability_mps2", r.accel_bias_instability_mps2, 1.0, "m/s^2");
    c.nonnegative("gyro.arw_deg_rth", r.gyro_arw_radprs, to_deg_rth, "deg/sqrt(h)");
    c.nonnegative("gyro.bias_instability_degph", r.gyro_bias_instability_radps, to_degph, "deg/h");
    if (r.accel_bias_instability_mps2 > 0.0) {
        c.positive("accel.bias_correlation_s", r.accel_bias_correlation_s, 1.0, "s");
    } else {
        c.nonnegative("accel.bias_correlation_s", r.accel_bias_correlation_s, 1.0, "s");
    }
    if (r.gyro_bias_instability_radps > 0.0) {
        c.positive("gyro.bias_correlation_s", r.gyro_bias_correlation_s, 1.0, "s");
    } else {
        c.nonnegative("gyro.bias_correlation_s", r.gyro_bias_correlation_s, 1.0, "s");
    }

    // --- [disturbance] (3)
    c.nonnegative("disturbance.frequency_hz", s.disturbance_frequency_hz, 1.0, "Hz");
    for (int i = 0; i < 3; ++i) {
        c.finite(idx("disturbance.phase_deg", i), s.disturbance_phase_rad[i], to_deg, "deg");
    }

    // --- [timing]
    const Timing& t = s.timing;
    c.positive("timing.t1_s", t.t1_s, 1.0, "s");
    c.positive("timing.t_s", t.t_s, 1.0, "s");
    c.positive("timing.duration_s", t.duration_s, 1.0, "s");
    const bool t1_ok = std::isfinite(t.t1_s) && t.t1_s > 0.0;
    bool t_ok = std::isfinite(t.t_s) && t.t_s > 0.0;
    const bool dur_ok = std::isfinite(t.duration_s) && t.duration_s > 0.0;
    if (t1_ok && t_ok && !whole_multiple(t.t_s, t.t1_s)) {
        c.fail("timing.t_s", t.t_s,
               "must be a whole multiple (>= 1) of timing.t1_s = " + num(t.t1_s) + " (s)");
        t_ok = false;  // the checks below against T would only repeat this one
    }
    bool steps_ok = t_ok && dur_ok;  // duration_s is a whole number of T steps
    if (t1_ok && dur_ok && t.duration_s / t.t1_s > kMaxTicks) {
        c.fail("timing.duration_s", t.duration_s,
               "must be at most " + num(kMaxTicks) + " ticks of timing.t1_s = " + num(t.t1_s));
        steps_ok = false;
    }
    if (steps_ok && !whole_multiple(t.duration_s, t.t_s)) {
        c.fail("timing.duration_s", t.duration_s,
               "must be a whole multiple of timing.t_s = " + num(t.t_s) + " (s)");
        steps_ok = false;
    }
    bool avg_ok = false;
    if (c.finite("timing.average_from_s", t.average_from_s, 1.0, "s")) {
        if (t.average_from_s < 0.0 || (dur_ok && t.average_from_s >= t.duration_s)) {
            c.fail("timing.average_from_s", t.average_from_s,
                   "must be in [0, timing.duration_s = " + num(t.duration_s) + ") (s)");
        } else if (steps_ok) {
            if (!whole_multiple(t.duration_s - t.average_from_s, t.t_s)) {
                c.fail("timing.average_from_s", t.average_from_s,
                       "the averaging window [average_from_s, duration_s = " + num(t.duration_s) +
                           ") must be a whole number (>= 1) of T = " + num(t.t_s) +
                           " s steps (42)");
            } else {
                avg_ok = true;
            }
        }
    }

    // --- [filters] (6)-(7), (9)-(10), (40)-(41)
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
        c.range("filters." + name + "_ripple_db", p.ripple_db, 1.0, "dB", 0.0, false, 3.0, true);
    };
    filter("t1", s.filters.t1, t.t1_s, "timing.t1_s", t1_ok);
    filter("t", s.filters.t, t.t_s, "timing.t_s", t_ok);
    filter("chi", s.filters.chi, t.t_s, "timing.t_s", t_ok);

    // --- [observer] (30)-(38)
    const ObserverDesign& o = s.observer;
    c.positive("observer.leveling_bandwidth_radps", o.leveling_bandwidth_radps, 1.0, "rad/s");
    c.positive("observer.vertical_bandwidth_radps", o.vertical_bandwidth_radps, 1.0, "rad/s");
    c.range("observer.vertical_damping", o.vertical_damping, 1.0, "1", 0.0, false, 3.0, true);
    c.positive("observer.azimuth_bandwidth_radps", o.azimuth_bandwidth_radps, 1.0, "rad/s");
    c.range("observer.azimuth_damping", o.azimuth_damping, 1.0, "1", 0.0, false, 3.0, true);
    c.positive("observer.drift_bandwidth_radps", o.drift_bandwidth_radps, 1.0, "rad/s");
    c.range("observer.drift_damping", o.drift_damping, 1.0, "1", 0.0, false, 3.0, true);
    const bool filter_ok = c.finite("observer.filter_start_s", o.filter_start_s, 1.0, "s");
    const bool coarse_ok = c.finite("observer.coarse_from_s", o.coarse_from_s, 1.0, "s");
    const bool start_ok = c.finite("observer.start_s", o.start_s, 1.0, "s");
    if (coarse_ok && o.coarse_from_s < 0.0) {
        c.fail("observer.coarse_from_s", o.coarse_from_s, "must be >= 0 (s)");
    }
    if (coarse_ok && start_ok && !(o.coarse_from_s < o.start_s)) {
        c.fail("observer.coarse_from_s", o.coarse_from_s,
               "must be < observer.start_s = " + num(o.start_s) + " (s)");
    }
    if (start_ok && avg_ok && !(o.start_s < t.average_from_s)) {
        c.fail("observer.start_s", o.start_s,
               "must be < timing.average_from_s = " + num(t.average_from_s) + " (s)");
    }
    if (filter_ok && o.filter_start_s < 0.0) {
        c.fail("observer.filter_start_s", o.filter_start_s, "must be >= 0 (s)");
    } else if (filter_ok && start_ok && !(o.filter_start_s < o.start_s)) {
        c.fail("observer.filter_start_s", o.filter_start_s,
               "must be < observer.start_s = " + num(o.start_s) + " (s)");
    }

    // --- [dispersion] (issue 6)
    const Dispersion& d = s.dispersion;
    for (int i = 0; i < 3; ++i) {
        c.nonnegative(idx("dispersion.accel_bias_sigma_mps2", i), d.accel_bias_sigma_mps2[i], 1.0,
                      "m/s^2");
        c.nonnegative(idx("dispersion.gyro_drift_sigma_degph", i), d.gyro_drift_sigma_radps[i],
                      to_degph, "deg/h");
        c.nonnegative(idx("dispersion.accel_scale_sigma", i), d.accel_scale_sigma[i], 1.0, "1");
        c.nonnegative(idx("dispersion.gyro_scale_sigma", i), d.gyro_scale_sigma[i], 1.0, "1");
        c.nonnegative(idx("dispersion.alpha0_sigma_arcmin", i), d.alpha0_sigma_rad[i], to_arcmin,
                      "arcmin");
    }

    // --- [earth] (1)
    const EarthConstants& e = s.earth;
    c.positive("earth.g_equator_mps2", e.g_equator_mps2, 1.0, "m/s^2");
    c.range("earth.gravity_beta", e.gravity_beta, 1.0, "1", 0.0, true, 0.1, false);
    c.positive("earth.omega_radps", e.omega_radps, 1.0, "rad/s");
    c.range("earth.eccentricity_sq", e.eccentricity_sq, 1.0, "1", 0.0, true, 1.0, false);
    c.positive("earth.semi_major_axis_m", e.semi_major_axis_m, 1.0, "m");

    // --- [flight] (issue 5)
    if (s.flight.present) {
        c.abs_below("flight.thrust_mps2", s.flight.thrust_mps2, 1.0, "m/s^2", 1000.0, false);
        c.finite("flight.pitch_rate_degps", s.flight.pitch_rate_radps, to_deg, "deg/s");
        if (c.finite("flight.duration_s", s.flight.duration_s, 1.0, "s")) {
            if (!(s.flight.duration_s > 0.0)) {
                c.fail("flight.duration_s", s.flight.duration_s, "must be > 0 (s)");
            } else if (t1_ok && !whole_multiple(s.flight.duration_s, t.t1_s)) {
                c.fail("flight.duration_s", s.flight.duration_s,
                       "must be a whole multiple of timing.t1_s = " + num(t.t1_s) + " (s)");
            }
        }
    }
    return c.out;
}

}  // namespace sinsalign
