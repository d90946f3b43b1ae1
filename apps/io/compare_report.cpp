#include "io/compare_report.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "io/report.hpp"
#include "sinsalign/core/text.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;
using namespace sinsalign::units;

namespace {

/// Estimate minus truth (α_y wrapped), the Monte Carlo's convention.
struct Errors {
    Vec3 alpha_rad;
    Vec3 eps3_radps;
    double delta_ay0_mps2;
};

Errors minus_truth(const Vec3& alpha, const Vec3& eps3, double day0, const Scenario& s,
                   const StaticTruth& t) {
    const McErrors m = estimate_errors(alpha, eps3, day0, t, s.alpha0_rad);  // montecarlo.hpp
    Errors e;
    e.alpha_rad = Vec3(m[kErrAlphaX], m[kErrAlphaY], m[kErrAlphaZ]);
    e.eps3_radps = Vec3(m[kErrEps3X], m[kErrEps3Y], eps3.z());  // ε̂_z3 is not estimated: 0
    e.delta_ay0_mps2 = m[kErrDeltaAy0];
    return e;
}

ordered_json errors_json(const Errors& e) {
    return {{"alpha_arcmin", vec_json(e.alpha_rad, kArcmin)},
            {"eps3_degph", vec_json(e.eps3_radps, kDegph)},
            {"delta_ay0_mps2", e.delta_ay0_mps2}};
}
}  // namespace

InformationBound scenario_bound(const Scenario& s) {
    return information_bound(s.site(), s.alpha0_rad, s.random.gyro_arw_radprs,
                             s.random.accel_vrw_mpsprs, s.timing.duration_s);
}

ordered_json comparison_json(const Scenario& s, const ComparisonRun& c) {
    const StaticTruth& t = c.truth.truth;
    const AnalyticSolution& a = c.truth.analytic;
    ordered_json j;
    j["site"] = {{"latitude_deg", rad_to_deg(s.latitude_rad)},
                 {"azimuth_deg", rad_to_deg(s.azimuth_rad)}};
    j["truth"] = {{"alpha0_arcmin", vec_json(s.alpha0_rad, kArcmin)},
                  {"eps3_sigma_degph", vec_json(t.eps3_sigma, kDegph)},
                  {"delta_a0_sigma_mps2", vec_json(t.delta_a0_sigma)}};
    j["analytic_limit"] = {{"alpha_arcmin", vec_json(a.beta_rad, kArcmin)},
                           {"eps3_degph", vec_json(a.eps3_radps, kDegph)},
                           {"delta_ay0_mps2", a.delta_ay0_mps2},
                           {"minus_truth", errors_json(minus_truth(a.beta_rad, a.eps3_radps,
                                                                   a.delta_ay0_mps2, s, t))}};
    const InformationBound b = scenario_bound(s);
    j["information_bound"] = {
        {"record_s", s.timing.duration_s},
        {"gyro_arw_deg_rth", s.random.gyro_arw_radprs / deg_rth_to_rad_rts(1.0)},
        {"accel_vrw_mps_rth", s.random.accel_vrw_mpsprs / mps_rth_to_mps_rts(1.0)},
        {"sigma_alpha_arcmin", vec_json(b.alpha_rad, kArcmin)},
        {"sigma_eps3_degph", {b.eps3_radps.x() * kDegph, b.eps3_radps.y() * kDegph}},
        {"sigma_delta_ay0_mps2", b.delta_ay0_mps2}};
    ordered_json methods = ordered_json::object();
    for (const AlignmentEstimate& f : c.estimates) {
        ordered_json m;
        m["alpha_arcmin"] = vec_json(f.alpha_rad, kArcmin);
        m["eps3_degph"] = vec_json(f.eps3_radps, kDegph);
        m["delta_ay0_mps2"] = f.delta_ay0_mps2;
        m["quaternion"] = {f.q_0_1.w(), f.q_0_1.x(), f.q_0_1.y(), f.q_0_1.z()};
        Vec3 da = f.alpha_rad - a.beta_rad;
        da.y() = wrap_pi(da.y());
        m["minus_analytic"] = {{"alpha_arcmin", vec_json(da, kArcmin)},
                               {"eps3_degph", vec_json(f.eps3_radps - a.eps3_radps, kDegph)},
                               {"delta_ay0_mps2", f.delta_ay0_mps2 - a.delta_ay0_mps2}};
        m["minus_truth"] =
            errors_json(minus_truth(f.alpha_rad, f.eps3_radps, f.delta_ay0_mps2, s, t));
        if (const auto* cov = sigma_covariance(f, nullptr)) {
            const auto d = cov->diagonal().array().max(0.0).sqrt();
            m["sigma_alpha_arcmin"] = {d[0] * kArcmin, d[1] * kArcmin, d[2] * kArcmin};
            m["sigma_eps3_degph"] = {d[3] * kDegph, d[4] * kDegph};
            m["sigma_delta_ay0_mps2"] = d[5];
        }
        m["averaged_steps"] = f.averaged_steps;
        methods[f.method] = m;
    }
    j["methods"] = methods;
    return j;
}

void print_comparison(std::ostream& os, const Scenario& s, const ComparisonRun& c) {
    const StaticTruth& t = c.truth.truth;
    const AnalyticSolution& a = c.truth.analytic;
    char buf[256];
    os << "Methods side by side on the same pulses: estimate minus truth\n";
    std::snprintf(buf, sizeof buf, "%-16s %12s %12s %12s %12s %12s %12s\n", "method", "tilt x [']",
                  "azimuth [']", "tilt z [']", "drift N [deg/h]", "drift U [deg/h]",
                  "vert. acc [m/s2]");
    os << buf;
    const auto line = [&](const std::string& name, const Errors& e) {
        std::snprintf(buf, sizeof buf, "%-16s", name.c_str());
        os << buf;
        for (int i = 0; i < 3; ++i) os << ' ' << format_number("%12.5f", e.alpha_rad[i] * kArcmin);
        for (int i = 0; i < 2; ++i) os << ' ' << format_number("%12.6f", e.eps3_radps[i] * kDegph);
        os << ' ' << format_number("%12.3e", e.delta_ay0_mps2) << '\n';
    };
    line("analytic limit", minus_truth(a.beta_rad, a.eps3_radps, a.delta_ay0_mps2, s, t));
    for (const AlignmentEstimate& f : c.estimates)
        line(f.method, minus_truth(f.alpha_rad, f.eps3_radps, f.delta_ay0_mps2, s, t));
    if (s.random.any()) {
        const InformationBound b = scenario_bound(s);
        std::snprintf(buf, sizeof buf,
                      "information bound (1 sigma, %g s of white noise): tilt x %.4f', azimuth "
                      "%.4f', tilt z %.4f'\n",
                      s.timing.duration_s, b.alpha_rad.x() * kArcmin, b.alpha_rad.y() * kArcmin,
                      b.alpha_rad.z() * kArcmin);
        os << buf;
    }
}

void write_comparison_csv(std::ostream& os, const Scenario& s, const ComparisonRun& c) {
    const StaticTruth& t = c.truth.truth;
    os << "t_s";
    for (const AlignmentEstimate& f : c.estimates)
        for (const char* k : {"alpha_x_arcmin", "alpha_y_arcmin", "alpha_z_arcmin", "eps_x3_degph",
                              "eps_y3_degph", "delta_ay0_mps2"})
            os << ',' << f.method << '_' << k;
    os << '\n';
    if (c.histories.empty()) return;
    const std::size_t rows = c.histories.front().size();
    char buf[64];
    for (std::size_t r = 0; r < rows; ++r) {
        std::snprintf(buf, sizeof buf, "%.3f", c.histories.front()[r].t_s);
        os << buf;
        for (std::size_t m = 0; m < c.histories.size(); ++m) {
            const HistoryRow& h = c.histories[m][r];
            const bool averaging = (h.mean != 0.0).any() && h.t_s > s.timing.average_from_s;
            const auto& v = h.observing ? (averaging ? h.mean : h.chi_f) : h.chi;
            const Errors e = minus_truth(Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], 0.0), v[5], s, t);
            const double out[6] = {e.alpha_rad.x() * kArcmin, e.alpha_rad.y() * kArcmin,
                                   e.alpha_rad.z() * kArcmin, e.eps3_radps.x() * kDegph,
                                   e.eps3_radps.y() * kDegph, e.delta_ay0_mps2};
            for (double x : out) {
                if (h.observing) {
                    std::snprintf(buf, sizeof buf, ",%.9g", x);
                    os << buf;
                } else {
                    os << ',';
                }
            }
        }
        os << '\n';
    }
}

}  // namespace sinsalign::io
