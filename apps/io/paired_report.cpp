// Paired Monte Carlo comparison of the methods (paired_report.hpp; docs/montecarlo.md).
#include "io/paired_report.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>

#include "io/montecarlo_report.hpp"
#include "io/report.hpp"
#include "sinsalign/core/ned.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;

namespace {

constexpr double kZ95 = 1.959963984540054;
constexpr const char* kNed[3] = {"heading", "pitch", "roll"};

// Wilson-Hilferty: the p-quantile of chi-square with k degrees of freedom for the normal z.
double chi2_quantile(double z, double k) {
    const double c = 2.0 / (9.0 * k);
    const double r = 1.0 - c + z * std::sqrt(c);
    return k * r * r * r;
}

// Each method's own prediction (montecarlo.hpp: the chain model for the seed's observers, the
// method's covariance on the nominal scenario for kalman and i0kf, its fit's noise model for
// i0), in NED through the α → NED map of the nominal attitude.
void predict(MethodSpread& m, const Scenario& s, std::uint64_t seed) {
    const McPrediction p = predict_monte_carlo(s, m.method, seed);
    m.prediction_source = prediction_source_name(p.source);
    if (p.source == McPredictionSource::none) return;
    const Eigen::Matrix3d j = euler_ned_jacobian(s.site(), s.alpha0_rad);
    const Vec3 a(p.std_total[kErrAlphaX], p.std_total[kErrAlphaY], p.std_total[kErrAlphaZ]);
    const Vec3 ned = (j.array().square().matrix() * a.array().square().matrix()).cwiseSqrt();
    m.predicted = true;
    m.predicted_std = {ned[0], ned[1], ned[2]};
}

PairedDifference difference(const Site& site, const MethodSpread& m, const MethodSpread& b) {
    PairedDifference d;
    d.method = m.method;
    d.versus = b.method;
    const auto& rm = m.campaign.results;
    const auto& rb = b.campaign.results;
    std::vector<double> sq(rm.size()), diff(rm.size());
    for (std::size_t k = 0; k < rm.size(); ++k) {
        const double em = mc_ned_errors(site, rm[k], false)[0];
        const double eb = mc_ned_errors(site, rb[k], false)[0];
        sq[k] = em * em - eb * eb;
        diff[k] = em - eb;
    }
    const double n = static_cast<double>(rm.size());
    const ErrorStats s2 = sample_statistics(sq), s1 = sample_statistics(diff);
    const double sum_rms = m.ned[0].rms + b.ned[0].rms;
    const double half2 = kZ95 * s2.std / std::sqrt(n), half1 = kZ95 * s1.std / std::sqrt(n);
    d.rms_difference = m.ned[0].rms - b.ned[0].rms;
    if (sum_rms > 0) d.rms_ci95 = {(s2.mean - half2) / sum_rms, (s2.mean + half2) / sum_rms};
    d.mean_difference = s1.mean;
    d.mean_ci95 = {s1.mean - half1, s1.mean + half1};
    return d;
}

}  // namespace

std::array<double, 2> std_interval95(double s, long n) {
    if (n < 2) return {0.0, 0.0};
    const double k = static_cast<double>(n - 1);
    return {s * std::sqrt(k / chi2_quantile(kZ95, k)), s * std::sqrt(k / chi2_quantile(-kZ95, k))};
}

PairedPoint run_paired_point(const EditedPoint& p, const std::vector<std::string>& methods,
                             long runs, std::uint64_t seed, int threads) {
    PairedPoint out;
    out.point = p;
    const Site site = p.scenario.site();
    for (const std::string& name : methods) {
        MethodSpread m;
        m.method = name;
        CampaignOptions o;
        o.runs = runs;
        o.seed = seed;
        o.threads = threads;
        o.method = name;
        o.predict = false;
        m.campaign = run_campaign(p.scenario, o);
        m.ned = ned_error_statistics(site, m.campaign.results, false);
        for (int i = 0; i < 3; ++i) m.std_ci95[i] = std_interval95(m.ned[i].std, runs);
        predict(m, p.scenario, seed);
        out.methods.push_back(std::move(m));
    }
    std::size_t best = 0;
    for (std::size_t i = 1; i < out.methods.size(); ++i)
        if (out.methods[i].ned[0].rms < out.methods[best].ned[0].rms) best = i;
    out.best = out.methods[best].method;
    for (std::size_t i = 0; i < out.methods.size(); ++i)
        if (i != best)
            out.differences.push_back(difference(site, out.methods[i], out.methods[best]));
    return out;
}

namespace {

ordered_json method_json(const MethodSpread& m, const Scenario& s) {
    ordered_json j;
    for (int i = 0; i < 3; ++i) {
        const ErrorStats& e = m.ned[i];
        j[std::string(kNed[i]) + "_arcmin"] = {
            {"mean", e.mean * kArcmin},
            {"std", e.std * kArcmin},
            {"std_ci95", {m.std_ci95[i][0] * kArcmin, m.std_ci95[i][1] * kArcmin}},
            {"rms", e.rms * kArcmin},
            {"max_abs", e.max_abs * kArcmin},
            {"predicted_std",
             m.predicted ? ordered_json(m.predicted_std[i] * kArcmin) : ordered_json(nullptr)}};
    }
    j["prediction_source"] = m.prediction_source;
    const ordered_json mc = montecarlo_json(s, m.campaign);
    j["errors"] = mc["errors"];  // the seed's six errors of the same runs
    return j;
}

ordered_json difference_json(const PairedDifference& d) {
    return {
        {"versus", d.versus},
        {"heading_rms_difference_arcmin", d.rms_difference * kArcmin},
        {"heading_rms_difference_ci95_arcmin", {d.rms_ci95[0] * kArcmin, d.rms_ci95[1] * kArcmin}},
        {"heading_mean_difference_arcmin", d.mean_difference * kArcmin},
        {"heading_mean_difference_ci95_arcmin",
         {d.mean_ci95[0] * kArcmin, d.mean_ci95[1] * kArcmin}},
        {"significant", d.rms_ci95[0] > 0.0 || d.rms_ci95[1] < 0.0}};
}

}  // namespace

ordered_json paired_json(const std::vector<PairedPoint>& points, const std::vector<EditAxis>& axes,
                         long runs, std::uint64_t seed) {
    ordered_json j;
    add_document_header(j);
    j["command"] = "compare";
    j["runs"] = runs;
    j["seed"] = seed;
    j["paired"] = true;  // run k of every method: the same instrument and the same noise
    ordered_json keys = ordered_json::array();
    for (const EditAxis& a : axes) keys.push_back(a.name);
    j["keys"] = keys;
    ordered_json list = ordered_json::array();
    for (std::size_t p = 0; p < points.size(); ++p) {
        const PairedPoint& pt = points[p];
        ordered_json e;
        e["point"] = p;
        e["set"] = pt.point.set;
        if (!pt.point.moved.empty()) e["moved"] = pt.point.moved;
        e["duration_s"] = pt.point.scenario.timing.duration_s;
        e["average_from_s"] = pt.point.scenario.timing.average_from_s;
        ordered_json ms;
        for (const MethodSpread& m : pt.methods) ms[m.method] = method_json(m, pt.point.scenario);
        e["methods"] = ms;
        e["best_heading"] = pt.best;
        ordered_json ds;
        for (const PairedDifference& d : pt.differences) ds[d.method] = difference_json(d);
        e["paired_differences"] = ds;
        list.push_back(e);
    }
    j["points"] = list;
    return j;
}

void print_paired_table(std::ostream& os, const std::vector<PairedPoint>& points, long runs,
                        std::uint64_t seed) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "compare: every method on the same %ld Monte Carlo runs (seed %" PRIu64
                  "; paired); errors = estimate - truth, arcmin\n",
                  runs, seed);
    os << buf;
    for (const PairedPoint& pt : points) {
        const Scenario& s = pt.point.scenario;
        std::snprintf(buf, sizeof buf, "\n%s%s%.6g s, averaged from %.6g s\n",
                      pt.point.label.empty() ? "" : pt.point.label.c_str(),
                      pt.point.label.empty() ? "" : ": ", s.timing.duration_s,
                      s.timing.average_from_s);
        os << buf;
        std::snprintf(buf, sizeof buf, "  %-11s %-30s %10s %10s %10s %14s\n", "method",
                      "heading sigma (95 % CI)", "heading rms", "pitch sigma", "roll sigma",
                      "predicted");
        os << buf;
        for (const MethodSpread& m : pt.methods) {
            char ci[64], pred[32] = "none";
            std::snprintf(ci, sizeof ci, "%.4g (%.4g to %.4g)", m.ned[0].std * kArcmin,
                          m.std_ci95[0][0] * kArcmin, m.std_ci95[0][1] * kArcmin);
            if (m.predicted) std::snprintf(pred, sizeof pred, "%.4g", m.predicted_std[0] * kArcmin);
            std::snprintf(buf, sizeof buf, "  %-11s %-30s %10.4g %10.4g %10.4g %14s\n",
                          m.method.c_str(), ci, m.ned[0].rms * kArcmin, m.ned[1].std * kArcmin,
                          m.ned[2].std * kArcmin, pred);
            os << buf;
        }
        os << "  best heading: " << pt.best << '\n';
        for (const PairedDifference& d : pt.differences) {
            std::snprintf(buf, sizeof buf,
                          "    %s - %s: heading rms %+.4g arcmin (95 %% CI %+.4g to %+.4g)%s\n",
                          d.method.c_str(), d.versus.c_str(), d.rms_difference * kArcmin,
                          d.rms_ci95[0] * kArcmin, d.rms_ci95[1] * kArcmin,
                          d.rms_ci95[0] > 0.0 ? "" : " (not significant)");
            os << buf;
        }
    }
}

void write_paired_csv(std::ostream& os, const std::vector<PairedPoint>& points,
                      const std::vector<EditAxis>& axes) {
    os << "point";
    for (const EditAxis& a : axes) os << ',' << a.name;
    os << ",duration_s,method,heading_std_arcmin,heading_std_lo_arcmin,heading_std_hi_arcmin,"
          "heading_rms_arcmin,heading_mean_arcmin,pitch_std_arcmin,roll_std_arcmin,"
          "predicted_heading_std_arcmin\n";
    char buf[64];
    const auto put = [&](double v) {
        std::snprintf(buf, sizeof buf, ",%.10g", v);
        os << buf;
    };
    for (std::size_t p = 0; p < points.size(); ++p)
        for (const MethodSpread& m : points[p].methods) {
            os << p;
            for (const EditAxis& a : axes) os << ',' << points[p].point.set[a.name].dump();
            put(points[p].point.scenario.timing.duration_s);
            os << ',' << m.method;
            for (double v : {m.ned[0].std, m.std_ci95[0][0], m.std_ci95[0][1], m.ned[0].rms,
                             m.ned[0].mean, m.ned[1].std, m.ned[2].std})
                put(v * kArcmin);
            if (m.predicted)
                put(m.predicted_std[0] * kArcmin);
            else
                os << ',';
            os << '\n';
        }
}

}  // namespace sinsalign::io
