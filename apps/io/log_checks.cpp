#include "io/log_checks.hpp"

#include <cmath>
#include <cstdio>

#include "io/report.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/analytic.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;
using namespace sinsalign::units;

namespace {
/// NaN has no JSON form: a finding without a time gets no time key.
void put_if_finite(ordered_json& j, const char* key, double v) {
    if (std::isfinite(v)) j[key] = v;
}

/// The motion checks: the windows, each quantity's median and threshold, the largest turn.
ordered_json motion_json(const LogCheckResult& c) {
    ordered_json motion;
    motion["window_s"] = c.window_s;
    motion["windows"] = c.windows;
    motion["turn_median_arcsec"] = c.turn_median_arcsec;
    motion["turn_threshold_arcsec"] = c.turn_threshold_arcsec;
    motion["tilt_median_arcsec"] = c.tilt_median_arcsec;
    motion["tilt_threshold_arcsec"] = c.tilt_threshold_arcsec;
    motion["force_median_mps2"] = c.force_median_mps2;
    motion["force_threshold_mps2"] = c.force_threshold_mps2;
    double max_turn = 0.0, at = 0.0;
    for (const MotionSample& m : c.samples)
        if (m.turn_arcsec > max_turn) {
            max_turn = m.turn_arcsec;
            at = m.t_s;
        }
    motion["largest_turn_arcsec"] = max_turn;
    motion["largest_turn_at_s"] = at;
    motion["consistency_conclusive"] = c.consistency_conclusive;
    motion["consistency_slope"] = c.consistency_slope;
    motion["consistency_snr"] = c.consistency_snr;
    motion["consistency_seen"] = c.consistency_seen;
    motion["rigid_segments"] = c.rigid_segments;
    motion["rigid_ratio"] = c.rigid_ratio;
    motion["rigid_z"] = c.rigid_z;
    return motion;
}

ordered_json findings_json(const std::vector<LogFinding>& list) {
    ordered_json findings = ordered_json::array();
    for (const LogFinding& f : list) {
        ordered_json x;
        x["severity"] = severity_name(f.severity);
        x["code"] = f.code;
        x["value"] = f.value;
        x["threshold"] = f.threshold;
        put_if_finite(x, "t_s", f.t_s);
        put_if_finite(x, "log_time_s", f.log_time_s);
        x["message"] = f.message;
        findings.push_back(x);
    }
    return findings;
}
}  // namespace

ordered_json log_checks_json(const Scenario& s, const LogReport& rep) {
    const LogCheckResult& c = rep.checks;
    ordered_json j;
    j["format"] = log_format_name(rep.format);
    ordered_json meta = ordered_json::object();
    for (const LogMeta& m : rep.metadata) meta[m.key] = m.value;
    j["metadata"] = meta;
    j["ticks"] = c.ticks;
    j["duration_s"] = c.duration_s;
    j["first_time_s"] = rep.first_time_s;
    j["last_time_s"] = rep.last_time_s;
    j["mean_specific_force_mps2"] = vec_json(c.mean_specific_force_mps2);
    j["mean_rate_degph"] = vec_json(c.mean_rate_radps, 1.0 / kRadpsPerDegph);
    j["physics_checked"] = c.physics_checked;
    j["gravity"] = {{"specific_force_norm_mps2", c.specific_force_norm_mps2},
                    {"site_g_mps2", c.site_g_mps2},
                    {"difference_mps2", c.specific_force_norm_mps2 - c.site_g_mps2},
                    {"uncertainty_mps2", c.specific_force_uncertainty_mps2}};
    j["earth_rate"] = {{"rate_norm_degph", radps_to_degph(c.rate_norm_radps)},
                       {"earth_rate_degph", radps_to_degph(c.earth_rate_radps)},
                       {"relative_difference", c.rate_norm_radps / c.earth_rate_radps - 1.0},
                       {"uncertainty_degph", radps_to_degph(c.rate_uncertainty_radps)}};
    j["latitude"] = {{"measured_deg", rad_to_deg(c.latitude_measured_rad)},
                     {"site_deg", rad_to_deg(c.latitude_site_rad)},
                     {"difference_deg", rad_to_deg(c.latitude_measured_rad - c.latitude_site_rad)},
                     {"uncertainty_deg", rad_to_deg(c.latitude_uncertainty_rad)},
                     {"conclusive", c.latitude_conclusive}};
    j["motion"] = motion_json(c);
    j["findings"] = findings_json(c.findings);
    j["warnings"] = rep.warnings;
    if (c.ticks > 0) {
        const AnalyticSolution a =
            analytic_alignment(s.site(), c.mean_specific_force_mps2, c.mean_rate_radps);
        j["analytic_of_means"] = {{"beta_arcmin", vec_json(a.beta_rad, 1.0 / kRadPerArcmin)},
                                  {"delta_ay0_mps2", a.delta_ay0_mps2},
                                  {"eps3_degph", vec_json(a.eps3_radps, 1.0 / kRadpsPerDegph)}};
    }
    return j;
}

ordered_json log_window_json(const LogWindowReport& w) {
    return {{"from_s", w.from_s}, {"to_s", w.to_s}, {"rows", w.rows}, {"chosen", w.chosen}};
}

void print_log_window(std::ostream& os, const LogWindowReport& w) {
    const char* how = w.chosen == "auto"    ? "the longest static stretch, --window auto"
                      : w.chosen == "given" ? "--from/--to"
                                            : "the whole log";
    char buf[160];
    std::snprintf(buf, sizeof buf, "log window (%s): %ld rows, log time %.6g s to %.6g s\n", how,
                  w.rows, w.from_s, w.to_s);
    os << buf;
}

}  // namespace sinsalign::io
