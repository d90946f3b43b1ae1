#include "io/report.hpp"

#include <cstdio>
#include <string>

#include "sinsalign/units.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;
using namespace sinsalign::units;

namespace {
constexpr double kArcmin = 1.0 / kRadPerArcmin;
constexpr double kDegph = 1.0 / kRadpsPerDegph;

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}
std::string fmt3(const char* f, const Vec3& v, double scale = 1.0) {
    return "(" + fmt(f, v.x() * scale) + ", " + fmt(f, v.y() * scale) + ", " + fmt(f, v.z() * scale) +
           ")";
}
void row(std::ostream& os, const std::string& name, const std::string& eq, const std::string& value,
         const std::string& note = "") {
    char buf[512];
    std::snprintf(buf, sizeof buf, "%-34s %-10s %-46s %s\n", name.c_str(), eq.c_str(), value.c_str(),
                  note.c_str());
    os << buf;
}
}  // namespace

ordered_json vec_json(const Vec3& v, double scale) {
    return ordered_json::array({v.x() * scale, v.y() * scale, v.z() * scale});
}

ordered_json alignment_json(const Scenario& s, const AlignmentRun& run, bool with_filter) {
    const StaticTruth& t = run.truth;
    const AnalyticSolution& a = run.analytic;
    const MethodErrors& m = run.method;
    const Site site = s.site();
    ordered_json j;
    j["site"] = {{"latitude_deg", rad_to_deg(s.latitude_rad)},
                 {"azimuth_deg", rad_to_deg(s.azimuth_rad)},
                 {"g_mps2", site.g_mps2},
                 {"mu_rad", site.mu_rad}};
    ordered_json truth;
    truth["alpha0_arcmin"] = vec_json(s.alpha0_rad, kArcmin);
    truth["eps3_degph"] = vec_json(t.eps3, kDegph);
    truth["eps3_sigma_degph"] = vec_json(t.eps3_sigma, kDegph);
    truth["eps1_sigma_degph"] = vec_json(t.eps1_sigma, kDegph);
    truth["delta_a0_sigma_mps2"] = vec_json(t.delta_a0_sigma);
    truth["delta_a3_sigma_mps2"] = vec_json(t.delta_a3_sigma);
    truth["delta_a1_sigma_mps2"] = vec_json(t.delta_a1_sigma);
    if (s.has_truth) j["truth"] = truth;  // a configuration has none: no truth, no minus_truth
    ordered_json an;
    an["beta_arcmin"] = vec_json(a.beta_rad, kArcmin);
    an["delta_ay0_mps2"] = a.delta_ay0_mps2;
    an["eps3_degph"] = vec_json(a.eps3_radps, kDegph);
    an["quaternion"] = {a.q_0_1.w(), a.q_0_1.x(), a.q_0_1.y(), a.q_0_1.z()};
    // The methodical errors as the seed's table reports them (δα̂ = α(0) − β, δε̂_3 = ε_3^Σ − ε̂_3^c,
    // "determined according to (20), (26), (29)"), then what each formula predicts.
    if (s.has_truth)
    an["method_error"] = {
        {"alpha_arcmin", vec_json(m.alpha_actual_rad, kArcmin)},
        {"alpha_formula_arcmin", vec_json(m.alpha_rad, kArcmin)},
        {"alpha3_arcmin", vec_json(m.alpha3_rad, kArcmin)},
        {"eps3_degph", vec_json(m.eps3_actual_radps, kDegph)},
        {"eps3_formula_degph", vec_json(m.eps3_radps, kDegph)},
        {"eps3_exact_degph", vec_json(m.eps3_exact_radps, kDegph)}};
    j["analytic"] = an;
    if (with_filter) {
        const AlignmentEstimate& f = run.filter;
        ordered_json fj;
        fj["alpha_arcmin"] = vec_json(f.alpha_rad, kArcmin);
        fj["delta_ay0_mps2"] = f.delta_ay0_mps2;
        fj["eps3_degph"] = vec_json(f.eps3_radps, kDegph);
        fj["eps0_degph"] = vec_json(f.eps0_radps, kDegph);
        fj["eps1_degph"] = vec_json(f.eps1_radps, kDegph);
        fj["quaternion"] = {f.q_0_1.w(), f.q_0_1.x(), f.q_0_1.y(), f.q_0_1.z()};
        fj["minus_analytic"] = {
            {"alpha_arcmin", vec_json(f.alpha_rad - a.beta_rad, kArcmin)},
            {"eps3_degph", vec_json(f.eps3_radps - a.eps3_radps, kDegph)},
            {"delta_ay0_mps2", f.delta_ay0_mps2 - a.delta_ay0_mps2}};
        if (s.has_truth)
        fj["minus_truth"] = {
            {"alpha_arcmin", vec_json(f.alpha_rad - s.alpha0_rad, kArcmin)},
            {"eps3_degph", vec_json(f.eps3_radps - Vec3(t.eps3_sigma.x(), t.eps3_sigma.y(), 0.0), kDegph)},
            {"delta_ay0_mps2", f.delta_ay0_mps2 - t.delta_a0_sigma.y()}};
        fj["coarse_start"] = {{"beta_arcmin", vec_json(f.coarse.beta_rad, kArcmin)},
                              {"delta_ay0_mps2", f.coarse.delta_ay0_mps2},
                              {"eps3_degph", vec_json(f.coarse.eps3_radps, kDegph)}};
        fj["averaged_steps"] = f.averaged_steps;
        j["filter"] = fj;
    }
    return j;
}

void print_table(std::ostream& os, const Scenario& s, const AlignmentRun& run, bool with_filter) {
    const StaticTruth& t = run.truth;
    const AnalyticSolution& a = run.analytic;
    const MethodErrors& m = run.method;
    os << "Results of the alignment (the seed's section 7 table; angles in arcmin, drifts in deg/h)\n";
    row(os, "quantity", "eq.", "value", with_filter ? "filter - analytic" : "");
    row(os, "phi, N, deg", "(1)",
        fmt("%.4f", rad_to_deg(s.latitude_rad)) + ", " + fmt("%.4f", rad_to_deg(s.azimuth_rad)));
    const bool truth = s.has_truth;  // a configuration: the rows of truth are omitted
    if (truth) {
    row(os, "f, Hz", "(3)", fmt("%.6g", s.disturbance_frequency_hz));
    row(os, "Delta a_1, m/s^2", "(2)", fmt3("%.6g", s.accel.bias));
    row(os, "eps_1, deg/h", "(2)", fmt3("%.6g", s.gyro.bias, kDegph));
    row(os, "A, m/s^2", "(3)", fmt3("%.6g", s.accel.disturbance));
    row(os, "B, deg/h", "(3)", fmt3("%.6g", s.gyro.disturbance, kDegph));
    row(os, "dK_m^W", "(5)", fmt3("%.6g", s.accel.scale_error));
    row(os, "dK_m^phi", "(5)", fmt3("%.6g", s.gyro.scale_error));
    row(os, "alpha(0), arcmin", "(2)", fmt3("%.3f", s.alpha0_rad, kArcmin));
    }
    row(os, "beta, arcmin", "(17),(24)", fmt3("%.3f", a.beta_rad, kArcmin));
    if (with_filter) {
        const AlignmentEstimate& f = run.filter;
        row(os, "alpha^, arcmin", "(44)", fmt3("%.3f", f.alpha_rad, kArcmin),
            fmt3("%+.4f", f.alpha_rad - a.beta_rad, kArcmin));
    }
    if (truth) {
    row(os, "d alpha_3(0), arcmin", "(29)", fmt3("%.3f", m.alpha3_rad, kArcmin));
    row(os, "d alpha(0) = alpha - beta, arcmin", "(20),(26)", fmt3("%.4f", m.alpha_actual_rad, kArcmin),
        "formula " + fmt3("%.4f", m.alpha_rad, kArcmin));
    row(os, "Delta a_0^Sigma, m/s^2", "(12)", fmt3("%.4e", t.delta_a0_sigma));
    row(os, "Delta a_3^Sigma, m/s^2", "(12)", fmt3("%.4e", t.delta_a3_sigma));
    }
    row(os, "Delta a^_y0^c, m/s^2", "(19)", fmt("%.6e", a.delta_ay0_mps2));
    if (with_filter) {
        const AlignmentEstimate& f = run.filter;
        row(os, "Delta a^_y0, m/s^2", "(34)", fmt("%.6e", f.delta_ay0_mps2),
            fmt("%+.3e", f.delta_ay0_mps2 - a.delta_ay0_mps2));
    }
    if (truth) {
    row(os, "eps_3, deg/h", "(4)", fmt3("%.5f", t.eps3, kDegph));
    row(os, "eps_3^Sigma, deg/h", "(12)", fmt3("%.5f", t.eps3_sigma, kDegph));
    }
    row(os, "eps^_3^c, deg/h", "(27)", fmt3("%.5f", a.eps3_radps, kDegph));
    if (with_filter) {
        const AlignmentEstimate& f = run.filter;
        row(os, "eps^_3^Sigma, deg/h", "(45)", fmt3("%.5f", f.eps3_radps, kDegph),
            fmt3("%+.6f", f.eps3_radps - a.eps3_radps, kDegph));
        row(os, "eps^_1, deg/h", "(45)", fmt3("%.5f", f.eps1_radps, kDegph));
    }
    if (truth)
    row(os, "d eps_3 = eps_3^S - eps^_3, deg/h", "(28),(29)",
        fmt3("%.5f", m.eps3_actual_radps, kDegph),
        "(28) " + fmt3("%.5f", m.eps3_exact_radps, kDegph) + " (29) " +
            fmt3("%.5f", m.eps3_radps, kDegph));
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
        std::snprintf(buf, sizeof buf, "%.3f,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", r.t_s, r.rate[3],
                      r.rate[4], r.rate[5], r.rate[0] * kDegph, r.rate[1] * kDegph,
                      r.rate[2] * kDegph);
        os << buf;
    }
}

}  // namespace sinsalign::io
