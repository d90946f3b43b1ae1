#include "io/report.hpp"

#include <cstdio>
#include <string>

#include "sinsalign/core/ned.hpp"
#include "sinsalign/core/text.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;
using namespace sinsalign::units;

namespace {

std::string fmt(const char* f, double v) { return format_number(f, v); }
std::string fmt3(const char* f, const Vec3& v, double scale = 1.0) {
    return "(" + fmt(f, v.x() * scale) + ", " + fmt(f, v.y() * scale) + ", " +
           fmt(f, v.z() * scale) + ")";
}
void row(std::ostream& os, const std::string& name, const std::string& eq, const std::string& value,
         const std::string& note = "") {
    char buf[512];
    std::snprintf(buf, sizeof buf, "%-50s %-26s %-46s %s\n", name.c_str(), eq.c_str(),
                  value.c_str(), note.c_str());
    os << buf;
}
}  // namespace

ordered_json vec_json(const Vec3& v, double scale) {
    return ordered_json::array({v.x() * scale, v.y() * scale, v.z() * scale});
}

void add_document_header(ordered_json& j) {
    j["tool_version"] = SINSALIGN_VERSION;
    j["schema_version"] = kSchemaVersion;
}

namespace {
bool has_imu_axes(const ImuAxes* imu) {
    return imu != nullptr && imu->present && imu->determinant() == 1;
}

/// The attitude of the IMU's own axes: v_body = M v_imu with M(i, axis[i]) = sign[i] ([imu]
/// axes), so q_ned_imu = q_ned_body ∘ q_body_imu; the same for every mapping of the same IMU.
Quat q_ned_imu(const Quat& q_ned_body, const ImuAxes& imu) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (int i = 0; i < 3; ++i) m(i, imu.axis[i]) = imu.sign[i];
    Quat qi = (q_ned_body * Quat(m)).normalized();
    if (qi.w() < 0.0) qi.coeffs() = -qi.coeffs();
    return qi;
}
}  // namespace

ordered_json ned_json(const Site& site, const Quat& q_0_1, const ImuAxes* imu) {
    constexpr double kDeg = 1.0 / kRadPerDeg;
    const Quat q = q_ned_body(site, q_0_1);
    const Vec3 e = euler_ned_rad(q);
    const RocketAxis r = rocket_axis(q);
    ordered_json j;
    j["q_ned_body"] = {q.w(), q.x(), q.y(), q.z()};
    j["euler_ned_deg"] = {{"yaw", e[0] * kDeg}, {"pitch", e[1] * kDeg}, {"roll", e[2] * kDeg}};
    j["rocket_axis_deg"] = {{"elevation", r.elevation_rad * kDeg},
                            {"azimuth", r.azimuth_rad * kDeg},
                            {"roll", r.roll_rad * kDeg}};
    if (has_imu_axes(imu)) {
        const Quat qi = q_ned_imu(q, *imu);
        const Vec3 ei = euler_ned_rad(qi);
        j["q_ned_imu"] = {qi.w(), qi.x(), qi.y(), qi.z()};
        j["euler_ned_imu_deg"] = {
            {"roll", ei[2] * kDeg}, {"pitch", ei[1] * kDeg}, {"yaw", ei[0] * kDeg}};
    }
    return j;
}

void add_ned_keys(ordered_json& j, const Scenario& s, const AlignmentRun& run) {
    const Site site = s.site();
    const auto add = [&](const char* part, const Quat& q_0_1) {
        if (!j.contains(part) || !j[part].is_object()) return;
        const ordered_json ned = ned_json(site, q_0_1, &s.imu);
        for (const auto& [k, v] : ned.items()) j[part][k] = v;
    };
    add("truth", run.truth.q_0_1);
    add("analytic", run.analytic.q_0_1);
    add("filter", run.filter.q_0_1);
    if (!s.has_truth) return;
    // estimate minus truth of euler_ned_deg, arcmin, wrapped (docs/cli.md: the signs)
    const Quat truth = q_ned_body(site, run.truth.q_0_1);
    const auto error = [&](const char* part, const Quat& q_0_1) {
        if (!j.contains(part) || !j[part].is_object()) return;
        const Vec3 d = euler_ned_difference_rad(q_ned_body(site, q_0_1), truth);
        j[part]["minus_truth"]["euler_ned_arcmin"] = {
            {"yaw", d[0] * kArcmin}, {"pitch", d[1] * kArcmin}, {"roll", d[2] * kArcmin}};
    };
    error("analytic", run.analytic.q_0_1);
    error("filter", run.filter.q_0_1);
}

ordered_json hand_over_json(const Site& site, double t_s, const Quat& q_0_1, const ImuAxes* imu) {
    ordered_json j;
    j["t_s"] = t_s;
    const ordered_json ned =
        ned_json(site, q_0_1, imu);  // a named object: items() of a temporary dangles
    for (const auto& [k, v] : ned.items()) j[k] = v;
    return j;
}

namespace {
/// filter.hand_over and truth.hand_over (issue 19): the attitude at the record's last sample.
void add_hand_over(ordered_json& j, const Scenario& s, const AlignmentRun& run) {
    const Site site = s.site();
    const HandOver& h = run.filter.hand_over;
    if (j.contains("filter")) {
        ordered_json ho = hand_over_json(site, h.t_s, h.q_0_1, &s.imu);
        ho["from"] = h.estimate_instant == AttitudeInstant::last_sample
                         ? "the method's estimate (attitude at the last sample)"
                         : (h.propagated ? "the mean attitude turned on by the measured increments"
                                         : "the mean attitude (not propagated)");
        if (s.has_truth) {
            Vec3 d = body_angles(h.q_0_1) - body_angles(run.truth_hand_over_q_0_1);
            d.y() = wrap_pi(d.y());
            // and in NED terms, as analytic and filter have them (issue 24)
            const Vec3 e = euler_ned_difference_rad(q_ned_body(site, h.q_0_1),
                                                    q_ned_body(site, run.truth_hand_over_q_0_1));
            ho["minus_truth"] = {
                {"alpha_arcmin", vec_json(d, kArcmin)},
                {"euler_ned_arcmin",
                 {{"yaw", e[0] * kArcmin}, {"pitch", e[1] * kArcmin}, {"roll", e[2] * kArcmin}}}};
        }
        j["filter"]["hand_over"] = ho;
        j["filter"]["estimate_instant"] = h.estimate_instant == AttitudeInstant::last_sample
                                              ? "last sample"
                                              : "mean attitude of the record";
    }
    if (s.has_truth && j.contains("truth"))
        j["truth"]["hand_over"] = hand_over_json(site, h.t_s, run.truth_hand_over_q_0_1);
}
}  // namespace

const Eigen::Matrix<double, 6, 6>* sigma_covariance(const AlignmentEstimate& f, std::string* from) {
    if (f.has_covariance) {
        if (from) *from = "the method's covariance at its last step (1 sigma)";
        return &f.covariance;
    }
    if (f.has_noise_covariance) {
        if (from)
            *from = f.method == "i0"
                        ? "the record's measured noise through the i0 fit's noise model (1 "
                          "sigma; the random part only: gyro drifts and accelerometer biases, "
                          "e.g. the heading's eps_east/(Omega cos phi), not included; "
                          "docs/methods.md)"
                        : "the record's measured noise through the observers' chain model (1 "
                          "sigma; the random part only: methodical errors (20)-(29) not "
                          "included; docs/methods.md)";
        return &f.noise_covariance;
    }
    return nullptr;
}

ordered_json sigma_json(const Site& site, const AlignmentEstimate& f) {
    std::string from;
    const Eigen::Matrix<double, 6, 6>* c = sigma_covariance(f, &from);
    if (c == nullptr) return nullptr;
    const Eigen::Matrix<double, 6, 6>& p = *c;
    const Eigen::Matrix3d jac = euler_ned_jacobian(site, f.alpha_rad);
    const Eigen::Matrix3d ned = jac * p.topLeftCorner<3, 3>() * jac.transpose();
    const auto sd = [](double v) { return v > 0.0 ? std::sqrt(v) : 0.0; };
    ordered_json j = {
        {"euler_ned_arcmin",
         {{"yaw", sd(ned(0, 0)) * kArcmin},
          {"pitch", sd(ned(1, 1)) * kArcmin},
          {"roll", sd(ned(2, 2)) * kArcmin}}},
        {"alpha_arcmin", vec_json(Vec3(sd(p(0, 0)), sd(p(1, 1)), sd(p(2, 2))), kArcmin)}};
    // a method that estimates no drift (i0: ε̂_3 = 0) has no σ of it
    if (f.method != "i0") j["eps3_degph"] = vec_json(Vec3(sd(p(3, 3)), sd(p(4, 4)), 0.0), kDegph);
    j["delta_ay0_mps2"] = sd(p(5, 5));
    j["from"] = from;
    return j;
}

ordered_json measured_noise_json(const AlignmentEstimate& f) {
    if (!f.noise_measured) return nullptr;
    constexpr double kRth = 60.0;  // 1/√s → 1/√h
    const char* axes[3] = {"x", "y", "z"};
    ordered_json gyro, accel;
    for (std::size_t i = 0; i < 3; ++i) {
        const ChannelNoise& g = f.noise[i];
        const ChannelNoise& a = f.noise[3 + i];
        gyro[axes[i]] = {{"arw_deg_rth", g.white / kRadPerDeg * kRth},
                         {"bias_instability_degph", g.gm_sigma * kDegph},
                         {"correlation_s", g.gm_correlation_s},
                         {"model", f.noise_fit[i].model},
                         {"chi2_per_dof", f.noise_fit[i].chi2_per_dof}};
        accel[axes[i]] = {{"vrw_mps_rth", a.white * kRth},
                          {"bias_instability_mps2", a.gm_sigma},
                          {"correlation_s", a.gm_correlation_s},
                          {"model", f.noise_fit[3 + i].model},
                          {"chi2_per_dof", f.noise_fit[3 + i].chi2_per_dof}};
    }
    return {{"gyro", gyro},
            {"accel", accel},
            {"from",
             "overlapping Allan deviation of each channel's raw increments over T, fitted as "
             "`sinsalign noise` fits a log (docs/noise.md)"}};
}

namespace {

ordered_json site_json(const Scenario& s, const Site& site) {
    ordered_json j = {{"latitude_deg", rad_to_deg(s.latitude_rad)},
                      {"azimuth_deg", rad_to_deg(s.azimuth_rad)},
                      {"g_mps2", site.g_mps2},
                      {"mu_rad", site.mu_rad}};
    if (s.geodetic_site) {  // added keys only: the seed's site (geocentric) prints as before
        j["geodetic_latitude_deg"] = rad_to_deg(s.geodetic_latitude_rad);
        j["height_m"] = s.height_m;
        j["gravity"] = "WGS-84 normal gravity at the geodetic latitude and height";
    }
    return j;
}

ordered_json truth_json(const Scenario& s, const StaticTruth& t) {
    ordered_json truth;
    truth["alpha0_arcmin"] = vec_json(s.alpha0_rad, kArcmin);
    truth["eps3_degph"] = vec_json(t.eps3, kDegph);
    truth["eps3_sigma_degph"] = vec_json(t.eps3_sigma, kDegph);
    truth["eps1_sigma_degph"] = vec_json(t.eps1_sigma, kDegph);
    truth["delta_a0_sigma_mps2"] = vec_json(t.delta_a0_sigma);
    truth["delta_a3_sigma_mps2"] = vec_json(t.delta_a3_sigma);
    truth["delta_a1_sigma_mps2"] = vec_json(t.delta_a1_sigma);
    return truth;
}

ordered_json analytic_json(const Scenario& s, const AnalyticSolution& a, const MethodErrors& m) {
    ordered_json an;
    an["beta_arcmin"] = vec_json(a.beta_rad, kArcmin);
    an["delta_ay0_mps2"] = a.delta_ay0_mps2;
    an["eps3_degph"] = vec_json(a.eps3_radps, kDegph);
    an["quaternion"] = {a.q_0_1.w(), a.q_0_1.x(), a.q_0_1.y(), a.q_0_1.z()};
    // The methodical errors as the seed's table reports them (δα̂ = α(0) − β, δε̂_3 = ε_3^Σ − ε̂_3^c,
    // "determined according to (20), (26), (29)"), then what each formula predicts.
    if (s.has_truth)
        an["method_error"] = {{"alpha_arcmin", vec_json(m.alpha_actual_rad, kArcmin)},
                              {"alpha_formula_arcmin", vec_json(m.alpha_rad, kArcmin)},
                              {"alpha3_arcmin", vec_json(m.alpha3_rad, kArcmin)},
                              {"eps3_degph", vec_json(m.eps3_actual_radps, kDegph)},
                              {"eps3_formula_degph", vec_json(m.eps3_radps, kDegph)},
                              {"eps3_exact_degph", vec_json(m.eps3_exact_radps, kDegph)}};
    return an;
}

ordered_json filter_json(const Scenario& s, const AlignmentRun& run) {
    const AlignmentEstimate& f = run.filter;
    const AnalyticSolution& a = run.analytic;
    ordered_json fj;
    fj["alpha_arcmin"] = vec_json(f.alpha_rad, kArcmin);
    fj["delta_ay0_mps2"] = f.delta_ay0_mps2;
    fj["eps3_degph"] = vec_json(f.eps3_radps, kDegph);
    fj["eps0_degph"] = vec_json(f.eps0_radps, kDegph);
    fj["eps1_degph"] = vec_json(f.eps1_radps, kDegph);
    fj["quaternion"] = {f.q_0_1.w(), f.q_0_1.x(), f.q_0_1.y(), f.q_0_1.z()};
    fj["minus_analytic"] = {{"alpha_arcmin", vec_json(f.alpha_rad - a.beta_rad, kArcmin)},
                            {"eps3_degph", vec_json(f.eps3_radps - a.eps3_radps, kDegph)},
                            {"delta_ay0_mps2", f.delta_ay0_mps2 - a.delta_ay0_mps2}};
    if (s.has_truth) {  // estimate minus truth, the one definition (montecarlo.hpp)
        const McErrors e = filter_errors(f, run.truth, s.alpha0_rad);
        fj["minus_truth"] = {
            {"alpha_arcmin", vec_json(Vec3(e[kErrAlphaX], e[kErrAlphaY], e[kErrAlphaZ]), kArcmin)},
            {"eps3_degph", vec_json(Vec3(e[kErrEps3X], e[kErrEps3Y], f.eps3_radps.z()), kDegph)},
            {"delta_ay0_mps2", e[kErrDeltaAy0]}};
    }
    fj["coarse_start"] = {{"beta_arcmin", vec_json(f.coarse.beta_rad, kArcmin)},
                          {"delta_ay0_mps2", f.coarse.delta_ay0_mps2},
                          {"eps3_degph", vec_json(f.coarse.eps3_radps, kDegph)}};
    fj["averaged_steps"] = f.averaged_steps;
    if (ordered_json sg = sigma_json(s.site(), f); !sg.is_null()) fj["sigma"] = sg;
    if (!f.noise_sigma_note.empty()) fj["sigma_note"] = f.noise_sigma_note;
    if (ordered_json mn = measured_noise_json(f); !mn.is_null()) fj["measured_noise"] = mn;
    return fj;
}

}  // namespace

ordered_json alignment_json(const Scenario& s, const AlignmentRun& run, bool with_filter) {
    ordered_json j;
    add_document_header(j);
    // the method of the result under "filter" (the analytic solution alone for --static)
    j["method"] = with_filter ? run.filter.method : std::string("analytic");
    j["site"] = site_json(s, s.site());
    if (s.has_truth) j["truth"] = truth_json(s, run.truth);  // a configuration has none
    j["analytic"] = analytic_json(s, run.analytic, run.method);
    if (with_filter) j["filter"] = filter_json(s, run);
    add_ned_keys(j, s, run);
    if (with_filter) add_hand_over(j, s, run);
    return j;
}

namespace {

/// What the rows of the table read: the truth, the analytic solution, its methodical errors, and
/// whether the scenario has a truth (a configuration does not: its rows of truth are left out).
struct TableParts {
    const StaticTruth& t;
    const AnalyticSolution& a;
    const MethodErrors& m;
    bool truth;
};
TableParts table_parts(const Scenario& s, const AlignmentRun& run) {
    return {run.truth, run.analytic, run.method, s.has_truth};
}

/// The rows of the attitude and the accelerometers' totals (17)-(29).
void print_attitude_rows(std::ostream& os, const Scenario& s, const AlignmentRun& run,
                         bool with_filter) {
    const auto& [t, a, m, truth] = table_parts(s, run);
    row(os, "attitude, analytic solution, arcmin", "beta (17),(24)",
        fmt3("%.3f", a.beta_rad, kArcmin));
    if (with_filter) {
        const AlignmentEstimate& f = run.filter;
        row(os, "attitude, filter, arcmin", "alpha^ (44)", fmt3("%.3f", f.alpha_rad, kArcmin),
            fmt3("%+.4f", f.alpha_rad - a.beta_rad, kArcmin));
    }
    if (truth)
        row(os, "attitude error, north/up/east axes, arcmin", "d alpha_3(0) (29)",
            fmt3("%.3f", m.alpha3_rad, kArcmin));
    if (truth)
        row(os, "method error of the analytic attitude, arcmin", "alpha - beta (20),(26)",
            fmt3("%.4f", m.alpha_actual_rad, kArcmin),
            "formula " + fmt3("%.4f", m.alpha_rad, kArcmin));
    if (truth)
        row(os, "total accelerometer error, launch frame, m/s^2", "Delta a_0^Sigma (12)",
            fmt3("%.4e", t.delta_a0_sigma));
    if (truth)
        row(os, "total accelerometer error, north/up/east, m/s^2", "Delta a_3^Sigma (12)",
            fmt3("%.4e", t.delta_a3_sigma));
}

/// The rows of the vertical accelerometer error and the drifts (27)-(29), (34), (45).
void print_drift_rows(std::ostream& os, const Scenario& s, const AlignmentRun& run,
                      bool with_filter) {
    const auto& [t, a, m, truth] = table_parts(s, run);
    row(os, "vertical accelerometer error, analytic, m/s^2", "Delta a^_y0^c (19)",
        fmt("%.6e", a.delta_ay0_mps2));
    if (with_filter) {
        const AlignmentEstimate& f = run.filter;
        row(os, "vertical accelerometer error, filter, m/s^2", "Delta a^_y0 (34)",
            fmt("%.6e", f.delta_ay0_mps2), fmt("%+.3e", f.delta_ay0_mps2 - a.delta_ay0_mps2));
    }
    if (truth)
        row(os, "gyro drift, north/up/east, deg/h", "eps_3 (4)", fmt3("%.5f", t.eps3, kDegph));
    if (truth)
        row(os, "total gyro error, north/up/east, deg/h", "eps_3^Sigma (12)",
            fmt3("%.5f", t.eps3_sigma, kDegph));
    row(os, "drift estimate, analytic, north/up/east, deg/h", "eps^_3^c (27)",
        fmt3("%.5f", a.eps3_radps, kDegph));
    if (with_filter) {
        const AlignmentEstimate& f = run.filter;
        row(os, "drift estimate, filter, north/up/east, deg/h", "eps^_3^Sigma (45)",
            fmt3("%.5f", f.eps3_radps, kDegph), fmt3("%+.6f", f.eps3_radps - a.eps3_radps, kDegph));
        row(os, "drift estimate, filter, body axes, deg/h", "eps^_1 (45)",
            fmt3("%.5f", f.eps1_radps, kDegph));
    }
    if (truth)
        row(os, "method error of the analytic drift estimate, deg/h", "eps_3^S - eps^_3 (28),(29)",
            fmt3("%.5f", m.eps3_actual_radps, kDegph),
            "(28) " + fmt3("%.5f", m.eps3_exact_radps, kDegph) + " (29) " +
                fmt3("%.5f", m.eps3_radps, kDegph));
}

}  // namespace

void print_table(std::ostream& os, const Scenario& s, const AlignmentRun& run, bool with_filter) {
    os << "Results of the alignment (the seed's section 7 table; angles in arcmin, drifts in "
          "deg/h)\n";
    os << "method: " << (with_filter ? run.filter.method : std::string("analytic solution only"))
       << " (its result is the row \"filter\")\n";
    const bool truth = s.has_truth;  // a configuration: the rows of truth are omitted
    row(os, "quantity", "symbol (eq.)", "value", with_filter ? "filter - analytic" : "");
    row(os, "launch latitude, launch azimuth, deg", "phi, N (1)",
        fmt("%.4f", rad_to_deg(s.latitude_rad)) + ", " + fmt("%.4f", rad_to_deg(s.azimuth_rad)));
    if (s.geodetic_site)
        row(os, "geodetic latitude deg, height m, gravity m/s^2 (WGS-84)", "",
            fmt("%.6f", rad_to_deg(s.geodetic_latitude_rad)) + ", " + fmt("%.1f", s.height_m) +
                ", " + fmt("%.7f", s.site().g_mps2));
    if (truth)
        row(os, "disturbance frequency, Hz", "f (3)", fmt("%.6g", s.disturbance_frequency_hz));
    if (truth)
        row(os, "accelerometer biases, body axes, m/s^2", "Delta a_1 (2)",
            fmt3("%.6g", s.accel.bias));
    if (truth)
        row(os, "gyro drifts, body axes, deg/h", "eps_1 (2)", fmt3("%.6g", s.gyro.bias, kDegph));
    if (truth)
        row(os, "accelerometer disturbance amplitudes, m/s^2", "A (3)",
            fmt3("%.6g", s.accel.disturbance));
    if (truth)
        row(os, "gyro disturbance amplitudes, deg/h", "B (3)",
            fmt3("%.6g", s.gyro.disturbance, kDegph));
    if (truth)
        row(os, "accelerometer scale errors", "dK_m^W (5)", fmt3("%.6g", s.accel.scale_error));
    if (truth) row(os, "gyro scale errors", "dK_m^phi (5)", fmt3("%.6g", s.gyro.scale_error));
    if (truth)
        row(os, "true attitude: tilt, azimuth, inclination, arcmin", "alpha(0) (2)",
            fmt3("%.3f", s.alpha0_rad, kArcmin));
    print_attitude_rows(os, s, run, with_filter);
    print_drift_rows(os, s, run, with_filter);
    print_ned_rows(os, s, run, with_filter);
}

void print_ned_rows(std::ostream& os, const Scenario& s, const AlignmentRun& run,
                    bool with_filter) {
    constexpr double kDeg = 1.0 / kRadPerDeg;
    const Site site = s.site();
    os << "Attitude in NED, deg (yaw, pitch, roll of the body axes, ZYX; rocket axis y1: "
          "elevation, "
          "azimuth, roll about y1; docs/cli.md)\n";
    const auto put = [&](const char* who, const Quat& q_0_1) {
        const Quat q = q_ned_body(site, q_0_1);
        const RocketAxis r = rocket_axis(q);
        row(os, std::string("yaw, pitch, roll, ") + who, "euler_ned_deg",
            fmt3("%.4f", euler_ned_rad(q), kDeg));
        row(os, std::string("rocket axis: elevation, azimuth, roll, ") + who, "rocket_axis_deg",
            fmt3("%.4f", Vec3(r.elevation_rad, r.azimuth_rad, r.roll_rad), kDeg));
        if (has_imu_axes(&s.imu)) {  // the IMU's own axes ([imu] axes), roll, pitch, yaw
            const Vec3 e = euler_ned_rad(q_ned_imu(q, s.imu));
            row(os, std::string("IMU axes: roll, pitch, yaw, ") + who, "euler_ned_imu_deg",
                fmt3("%.4f", Vec3(e[2], e[1], e[0]), kDeg));
        }
    };
    if (s.has_truth) put("truth", run.truth.q_0_1);
    put("analytic", run.analytic.q_0_1);
    if (with_filter) put("filter", run.filter.q_0_1);
    std::string from;
    if (const auto* p = with_filter ? sigma_covariance(run.filter, &from) : nullptr) {
        const Eigen::Matrix3d jac = euler_ned_jacobian(site, run.filter.alpha_rad);
        const Eigen::Matrix3d c = jac * p->topLeftCorner<3, 3>() * jac.transpose();
        const Vec3 sd = c.diagonal().cwiseMax(0.0).cwiseSqrt();
        row(os, "1 sigma of heading, pitch, roll, arcmin, filter",
            run.filter.has_covariance ? "its covariance" : "measured noise",
            fmt3("%.4f", sd, kArcmin));
    }
    if (s.has_truth) {
        const Quat truth = q_ned_body(site, run.truth.q_0_1);
        const auto err = [&](const char* who, const Quat& q_0_1) {
            const Vec3 d = euler_ned_difference_rad(q_ned_body(site, q_0_1), truth);
            row(os, std::string("error in heading, pitch, roll, arcmin, ") + who,
                "estimate - truth", fmt3("%+.4f", d, kArcmin));
        };
        err("analytic", run.analytic.q_0_1);
        if (with_filter) err("filter", run.filter.q_0_1);
    }
    if (!with_filter) return;
    const HandOver& h = run.filter.hand_over;
    os << "Attitude at hand-over (the last sample, t = " << fmt("%.3f", h.t_s) << " s), deg\n";
    if (s.has_truth) put("truth at hand-over", run.truth_hand_over_q_0_1);
    put(h.propagated ? "filter at hand-over (mean turned on)" : "filter at hand-over", h.q_0_1);
}

void write_history_csv(std::ostream& os, const std::vector<HistoryRow>& rows) {
    static const char* names[6] = {"alpha_x_arcmin", "alpha_y_arcmin", "alpha_z_arcmin",
                                   "eps3_x_degph",   "eps3_y_degph",   "delta_ay0_mps2"};
    static const double scale[6] = {kArcmin, kArcmin, kArcmin, kDegph, kDegph, 1.0};
    os << "t_s,observing";
    for (const char* suffix : {"", "_smoothed", "_mean"})
        for (const char* n : names) os << ',' << n << suffix;
    os << '\n';
    char buf[64];
    for (const HistoryRow& r : rows) {
        std::snprintf(buf, sizeof buf, "%.3f,%d", r.t_s, r.observing ? 1 : 0);
        os << buf;
        for (const Chi* c : {&r.chi, &r.chi_f, &r.mean})
            for (int i = 0; i < 6; ++i) {
                std::snprintf(buf, sizeof buf, ",%.10g", (*c)[i] * scale[i]);
                os << buf;
            }
        os << '\n';
    }
}

void write_rates_csv(std::ostream& os, const std::vector<HistoryRow>& rows) {
    os << "t_s,a1_x_mps2,a1_y_mps2,a1_z_mps2,omega1_x_degph,omega1_y_degph,omega1_z_degph\n";
    char buf[256];
    for (const HistoryRow& r : rows) {
        std::snprintf(buf, sizeof buf, "%.3f,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", r.t_s,
                      r.rate[3], r.rate[4], r.rate[5], r.rate[0] * kDegph, r.rate[1] * kDegph,
                      r.rate[2] * kDegph);
        os << buf;
    }
}

}  // namespace sinsalign::io
