#include "io/montecarlo_report.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <string>

#include "io/report.hpp"
#include "sinsalign/core/ned.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;
using namespace sinsalign::units;

double mc_error_unit(int i) noexcept {
    switch (i) {
        case kErrAlphaX:
        case kErrAlphaY:
        case kErrAlphaZ:
            return 1.0 / kRadPerArcmin;
        case kErrEps3X:
        case kErrEps3Y:
            return 1.0 / kRadpsPerDegph;
        default:
            return 1.0;
    }
}

namespace {

ordered_json ned_stats_json(const std::array<ErrorStats, 3>& st) {
    ordered_json j;
    for (int i = 0; i < 3; ++i)
        j[kNedErrorNames[i]] = {{"mean", st[i].mean * kArcmin},
                                {"std", st[i].std * kArcmin},
                                {"rms", st[i].rms * kArcmin},
                                {"max_abs", st[i].max_abs * kArcmin}};
    return j;
}
constexpr double kDeg = 1.0 / kRadPerDeg;

ordered_json stats_json(const McStats& st) {
    ordered_json j;
    for (int i = 0; i < kMcErrorCount; ++i) {
        const ErrorStats& e = st[static_cast<std::size_t>(i)];
        const double u = mc_error_unit(i);
        j[kMcErrorNames[i]] = {{"mean", e.mean * u},
                               {"std", e.std * u},
                               {"rms", e.rms * u},
                               {"max_abs", e.max_abs * u}};
    }
    return j;
}

ordered_json per_error(const McErrors& v, bool available = true) {
    ordered_json j;
    for (int i = 0; i < kMcErrorCount; ++i) {
        if (available)
            j[kMcErrorNames[i]] = v[i] * mc_error_unit(i);
        else
            j[kMcErrorNames[i]] = nullptr;
    }
    return j;
}

/// Sample std over predicted std per error; null where nothing is predicted.
ordered_json std_ratio_json(const Campaign& c) {
    ordered_json ratio;
    for (int i = 0; i < kMcErrorCount; ++i) {
        const double pred = c.prediction.std_total[i];
        if (pred > 0.0)
            ratio[kMcErrorNames[i]] = c.filter_stats[static_cast<std::size_t>(i)].std / pred;
        else
            ratio[kMcErrorNames[i]] = nullptr;
    }
    return ratio;
}

}  // namespace

Vec3 mc_ned_errors(const Site& site, const McRun& r, bool analytic) {
    const McErrors& e = analytic ? r.analytic : r.filter;
    const Vec3 est = r.values.alpha0_rad + Vec3(e[kErrAlphaX], e[kErrAlphaY], e[kErrAlphaZ]);
    return euler_ned_difference_rad(q_ned_body(site, body_turn(est)),
                                    q_ned_body(site, body_turn(r.values.alpha0_rad)));
}

std::array<ErrorStats, 3> ned_error_statistics(const Site& site, const std::vector<McRun>& runs,
                                               bool analytic) {
    std::array<std::vector<double>, 3> v;
    for (const McRun& r : runs) {
        const Vec3 d = mc_ned_errors(site, r, analytic);
        for (int i = 0; i < 3; ++i) v[i].push_back(d[i]);
    }
    return {sample_statistics(v[0]), sample_statistics(v[1]), sample_statistics(v[2])};
}

McRunStream::McRunStream(const Site& site, std::vector<std::ostream*> csv)
    : site_(site), csv_(std::move(csv)), ned_(6) {
    for (std::ostream* os : csv_) write_montecarlo_csv_header(*os, true);
}

void McRunStream::operator()(const McRun& r) {
    const Vec3 ned[2] = {mc_ned_errors(site_, r, false), mc_ned_errors(site_, r, true)};
    const double row[6] = {ned[0][0], ned[0][1], ned[0][2], ned[1][0], ned[1][1], ned[1][2]};
    ned_.add(row);
    for (std::ostream* os : csv_) write_montecarlo_csv_row(*os, r, ned);
}

McNedStats McRunStream::ned_statistics() {
    const std::vector<ErrorStats> st = ned_.statistics();
    McNedStats out;
    for (std::size_t i = 0; i < 3; ++i) {
        out.filter[i] = st[i];
        out.analytic[i] = st[3 + i];
    }
    return out;
}

ordered_json montecarlo_json(const Scenario& s, const Campaign& c, const McNedStats* ned) {
    const McPrediction& p = c.prediction;
    const bool has_prediction = p.source != McPredictionSource::none;
    ordered_json j;
    add_document_header(j);
    j["method"] = c.method;
    j["runs"] = c.runs;
    j["seed"] = c.seed;
    j["errors_instant"] = c.errors_instant == AttitudeInstant::last_sample
                              ? "attitude at the last sample (hand-over)"
                              : "mean attitude of the record";
    const Dispersion& d = s.dispersion;
    j["dispersion"] = {{"accel_bias_sigma_mps2", vec_json(d.accel_bias_sigma_mps2)},
                       {"gyro_drift_sigma_degph", vec_json(d.gyro_drift_sigma_radps, kDegph)},
                       {"accel_scale_sigma", vec_json(d.accel_scale_sigma)},
                       {"gyro_scale_sigma", vec_json(d.gyro_scale_sigma)},
                       {"alpha0_sigma_arcmin", vec_json(d.alpha0_sigma_rad, kArcmin)},
                       {"phase_uniform", d.phase_uniform}};
    const RandomErrors& r = s.random;
    j["random_errors"] = {{"gyro_arw_deg_rth", r.gyro_arw_radprs * 60.0 * kDeg},
                          {"gyro_bias_instability_degph", r.gyro_bias_instability_radps * kDegph},
                          {"gyro_bias_correlation_s", r.gyro_bias_correlation_s},
                          {"accel_vrw_mps_rth", r.accel_vrw_mpsprs * 60.0},
                          {"accel_bias_instability_mps2", r.accel_bias_instability_mps2},
                          {"accel_bias_correlation_s", r.accel_bias_correlation_s}};
    j["errors"] = stats_json(c.filter_stats);
    j["analytic_errors"] = stats_json(c.analytic_stats);
    // heading, pitch, roll errors of the body in NED (estimate - truth, arcmin; no prediction)
    j["errors_ned"] =
        ned_stats_json(ned ? ned->filter : ned_error_statistics(s.site(), c.results, false));
    j["analytic_errors_ned"] =
        ned_stats_json(ned ? ned->analytic : ned_error_statistics(s.site(), c.results, true));
    j["prediction_source"] = prediction_source_name(p.source);
    j["prediction_method"] = p.method;
    j["predicted_std"] = per_error(p.std_total, has_prediction);
    j["predicted_std_dispersion"] = per_error(p.std_dispersion, has_prediction);
    j["predicted_std_dispersion_linear"] = per_error(p.std_dispersion_linear, has_prediction);
    j["predicted_std_random"] = per_error(p.std_random, has_prediction);
    j["predicted_mean"] = per_error(p.mean, has_prediction);
    j["nominal_analytic_error"] = per_error(p.nominal_error);
    j["std_ratio"] = std_ratio_json(c);
    ordered_json teff, tloop;
    for (int k = 0; k < kNoisePathCount; ++k) {
        const char* name = noise_path_name(static_cast<NoisePath>(k));
        teff[name] = p.t_eff_s[static_cast<std::size_t>(k)];
        const double tl = p.t_loop_only_s[static_cast<std::size_t>(k)];
        if (tl > 0.0) tloop[name] = tl;
    }
    j["averaging_window_s"] = p.window_s;
    j["noise_equivalent_time_s"] = teff;
    j["noise_equivalent_time_loop_only_s"] = tloop;
    return j;
}

void write_montecarlo_csv_header(std::ostream& os, bool with_ned) {
    os << "index,stream_seed";
    const char* axes[3] = {"x", "y", "z"};
    const char* values[6][2] = {{"accel_bias", "mps2"}, {"gyro_drift", "degph"},
                                {"accel_scale", ""},    {"gyro_scale", ""},
                                {"alpha0", "arcmin"},   {"phase", "deg"}};
    for (const auto& v : values)
        for (const char* a : axes)
            os << ',' << v[0] << '_' << a << (v[1][0] != '\0' ? "_" : "") << v[1];
    for (const char* n : kMcErrorNames) os << ',' << n;
    for (const char* n : kMcErrorNames) os << ",analytic_" << n;
    if (with_ned) {
        for (const char* n : kNedErrorNames) os << ',' << n;
        for (const char* n : kNedErrorNames) os << ",analytic_" << n;
    }
    os << '\n';
}

void write_montecarlo_csv_row(std::ostream& os, const McRun& r, const Vec3* ned) {
    char buf[40];
    const auto put = [&](double v) {
        std::snprintf(buf, sizeof buf, ",%.17g", v);
        os << buf;
    };
    const auto put3 = [&](const Vec3& v, double scale) {
        for (int i = 0; i < 3; ++i) put(v[i] * scale);
    };
    std::snprintf(buf, sizeof buf, "%ld,%" PRIu64, r.index, r.stream_seed);
    os << buf;
    put3(r.values.accel_bias_mps2, 1.0);
    put3(r.values.gyro_drift_radps, kDegph);
    put3(r.values.accel_scale_error, 1.0);
    put3(r.values.gyro_scale_error, 1.0);
    put3(r.values.alpha0_rad, kArcmin);
    put3(r.values.phase_rad, kDeg);
    for (int i = 0; i < kMcErrorCount; ++i) put(r.filter[i] * mc_error_unit(i));
    for (int i = 0; i < kMcErrorCount; ++i) put(r.analytic[i] * mc_error_unit(i));
    if (ned != nullptr) {
        put3(ned[0], kArcmin);
        put3(ned[1], kArcmin);
    }
    os << '\n';
}

void write_montecarlo_csv(std::ostream& os, const Campaign& c, const Site* site) {
    write_montecarlo_csv_header(os, site != nullptr);
    for (const McRun& r : c.results) {
        if (site == nullptr) {
            write_montecarlo_csv_row(os, r, nullptr);
        } else {
            const Vec3 ned[2] = {mc_ned_errors(*site, r, false), mc_ned_errors(*site, r, true)};
            write_montecarlo_csv_row(os, r, ned);
        }
    }
}

void print_montecarlo_table(std::ostream& os, const Campaign& c, const Site* site,
                            const McNedStats* ned) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "Monte Carlo: %s, %ld runs, seed %" PRIu64 " (errors = estimate - truth, %s)\n",
                  c.method.c_str(), c.runs, c.seed,
                  c.errors_instant == AttitudeInstant::last_sample ? "at the last sample"
                                                                   : "of the mean attitude");
    os << buf;
    std::snprintf(buf, sizeof buf, "%-16s %13s %12s %13s %12s %12s %7s\n", "error", "filter mean",
                  "filter std", "analytic mean", "analytic std", "predicted", "ratio");
    os << buf;
    for (int i = 0; i < kMcErrorCount; ++i) {
        const auto k = static_cast<std::size_t>(i);
        const double u = mc_error_unit(i);
        const double pred = c.prediction.source == McPredictionSource::none
                                ? std::nan("")
                                : c.prediction.std_total[i];
        const double ratio = pred > 0.0 ? c.filter_stats[k].std / pred : std::nan("");
        std::snprintf(buf, sizeof buf, "%-16s %13.5g %12.5g %13.5g %12.5g %12.5g %7.3f\n",
                      kMcErrorNames[i], c.filter_stats[k].mean * u, c.filter_stats[k].std * u,
                      c.analytic_stats[k].mean * u, c.analytic_stats[k].std * u, pred * u, ratio);
        os << buf;
    }
    if (site == nullptr) return;
    const auto f = ned ? ned->filter : ned_error_statistics(*site, c.results, false);
    const auto a = ned ? ned->analytic : ned_error_statistics(*site, c.results, true);
    for (int i = 0; i < 3; ++i) {
        std::snprintf(buf, sizeof buf, "%-16s %13.5g %12.5g %13.5g %12.5g %12s %7s\n",
                      kNedErrorNames[i], f[i].mean * kArcmin, f[i].std * kArcmin,
                      a[i].mean * kArcmin, a[i].std * kArcmin, "-", "-");
        os << buf;
    }
}

}  // namespace sinsalign::io
