// `check FILE`'s report (issue 24): the one-line summary of a valid scenario and its physical
// set-up in plain words, for the CLI and the Python module alike.
#include "io/check_report.hpp"

#include <cmath>
#include <cstdio>

#include "sinsalign/core/ned.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/information_bound.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace sinsalign::io {

namespace {

std::string line_of(const char* f, double a, double b = 0, double c = 0, double d = 0,
                    double e = 0) {
    char buf[512];
    std::snprintf(buf, sizeof buf, f, a, b, c, d, e);
    return buf;
}

// The 1σ of the frame-3 components of body-frame errors of spreads sigma_1 (independent axes).
Vec3 frame3_sigma(const Site& site, const Vec3& alpha0, const Vec3& sigma_1) {
    const Eigen::Matrix3d r = (site.q_3_0 * body_turn(alpha0)).toRotationMatrix();  // 1 -> 3
    return (r.array().square().matrix() * sigma_1.array().square().matrix()).cwiseSqrt();
}

std::string site_line(const Site& site) {
    using namespace sinsalign::units;
    const double geodetic = site.latitude_rad + site.mu_rad;
    return line_of(
        "  site: geodetic latitude %.4f deg (geocentric %.4f), g %.5f m/s^2; Earth rate %.3f deg/h "
        "horizontal, %.3f deg/h vertical",
        rad_to_deg(geodetic), rad_to_deg(site.latitude_rad), site.g_mps2,
        site.earth.omega_radps * std::cos(geodetic) / kRadpsPerDegph,
        site.earth.omega_radps * std::sin(geodetic) / kRadpsPerDegph);
}

// What the truth of a simulation scenario allows: the rocket axis, the heading limit
// ε_E/(Ω cos φ) (26) and the level limits ∇/g (20) of the given biases and of the spreads.
void truth_lines(const Scenario& s, const Site& site, std::vector<std::string>& out) {
    using namespace sinsalign::units;
    const double omega_h = site.earth.omega_radps * std::cos(site.latitude_rad + site.mu_rad);
    const RocketAxis r = rocket_axis(q_ned_body(site, body_turn(s.alpha0_rad)));
    out.push_back(
        line_of("  rocket axis y1 (truth): elevation %.4f deg, azimuth %.4f deg, roll "
                "%.4f deg",
                rad_to_deg(r.elevation_rad), rad_to_deg(r.azimuth_rad), rad_to_deg(r.roll_rad)));
    // the methodical errors (20), (26) are truth minus estimate in α; NED: estimate − truth
    const Vec3 e =
        -(euler_ned_jacobian(site, s.alpha0_rad) * static_run(s).method.alpha_rad) / kRadPerArcmin;
    const auto z = [](double v) { return std::abs(v) < 5e-4 ? 0.0 : v; };
    out.push_back(
        line_of("  the given biases leave (estimate - truth): heading %+.3f arcmin "
                "(eps_E/(Omega cos phi), (26)), pitch %+.3f, roll %+.3f arcmin "
                "(Delta a/g, (20))",
                z(e[0]), z(e[1]), z(e[2])));
    const Vec3 eps = frame3_sigma(site, s.alpha0_rad, s.dispersion.gyro_drift_sigma_radps);
    const Vec3 acc = frame3_sigma(site, s.alpha0_rad, s.dispersion.accel_bias_sigma_mps2);
    if (eps.any() || acc.any())
        out.push_back(
            line_of("  the spreads of [dispersion] (1 sigma): heading %.3f arcmin (east "
                    "drift %.4g deg/h), level %.3f, %.3f arcmin (north, east)",
                    rad_to_arcmin(eps.z() / omega_h), eps.z() / kRadpsPerDegph,
                    rad_to_arcmin(acc.x() / site.g_mps2), rad_to_arcmin(acc.z() / site.g_mps2)));
    if (eps.z() > 0.2 * omega_h)
        out.push_back(
            line_of("  note: the drift spread is %.0f %% of the horizontal Earth rate: "
                    "these gyros cannot find north (heading 1 sigma %.1f deg)",
                    100.0 * eps.z() / omega_h, rad_to_deg(std::atan(eps.z() / omega_h))));
}

}  // namespace

std::string check_summary(const Scenario& s) {
    using namespace sinsalign::units;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "latitude %.6g deg, azimuth %.6g deg; %.6g s at T = %.6g s, T1 = %.6g s, "
                  "averaging from %.6g s",
                  rad_to_deg(s.latitude_rad), rad_to_deg(s.azimuth_rad), s.timing.duration_s,
                  s.timing.step_period_s, s.timing.sample_period_s, s.timing.average_from_s);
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

// The physical set-up in plain words (issue 24): the site, the truth's limits, and the white
// noise's information bound over the averaging window and the whole record.
std::vector<std::string> check_set_up_lines(const Scenario& s) {
    using namespace sinsalign::units;
    const Site site = s.site();
    std::vector<std::string> out{site_line(site)};
    if (s.has_truth) truth_lines(s, site, out);
    const double window = s.timing.duration_s - s.timing.average_from_s;
    const RandomErrors& r = s.random;
    if (r.gyro_arw_radprs > 0 || r.accel_vrw_mpsprs > 0) {
        const InformationBound w =
            information_bound(site, r.gyro_arw_radprs, r.accel_vrw_mpsprs, window);
        const InformationBound a =
            information_bound(site, r.gyro_arw_radprs, r.accel_vrw_mpsprs, s.timing.duration_s);
        out.push_back(
            line_of("  white noise (information bound, 1 sigma): heading %.3f arcmin, "
                    "level %.4f arcmin over the %.0f s averaging window; heading %.3f "
                    "arcmin over the whole %.0f s",
                    rad_to_arcmin(w.azimuth_rad), rad_to_arcmin(w.level_rad), window,
                    rad_to_arcmin(a.azimuth_rad), s.timing.duration_s));
    }
    return out;
}

}  // namespace sinsalign::io
