// `sinsalign noise` (noise_report.hpp; docs/noise.md): reading a static record, its report.
#include "io/noise_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "io/log_ticks.hpp"
#include "io/report.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign::io {

using nlohmann::ordered_json;
using namespace sinsalign::units;

namespace {

constexpr std::size_t kPrefix = 20000;  // increments kept per channel for detect_quantum
constexpr const char* kAxes[3] = {"x", "y", "z"};

std::string num(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

const LogMeta* find_meta(const std::vector<LogMeta>& meta, const char* key) {
    for (const LogMeta& m : meta)
        if (m.key == key) return &m;
    return nullptr;
}

double meta_number(const std::string& log, const LogMeta& m) {
    char* end = nullptr;
    const double v = std::strtod(m.value.c_str(), &end);
    if (end == m.value.c_str() || *end != '\0' || !std::isfinite(v) || v <= 0)
        throw InputError(log + ":" + std::to_string(m.line) + ": " + m.key + " = " + m.value +
                         ": expected a positive number");
    return v;
}

// The channels' accumulators and the first increments of the window.
struct Accumulators {
    std::vector<AllanAccumulator> acc;
    std::vector<std::vector<double>> prefix = std::vector<std::vector<double>>(6);
    long ticks = 0;
    explicit Accumulators(double t1) : acc(6, AllanAccumulator(t1)) {}
    void add(const Array6& inc) {
        for (int c = 0; c < 6; ++c) {
            acc[c].add(inc[c]);
            if (prefix[c].size() < kPrefix) prefix[c].push_back(inc[c]);
        }
        ++ticks;
    }
};

// What the log, the configuration and the metadata say before the rows are read.
struct Setup {
    LogFormat format = LogFormat::automatic;
    double t1_s = 0.0;
    Array6 weights = Array6::Zero();  // 0: none known
    std::string weight_source;
    ImuAxes axes;
};

Setup setup_of(const NoiseInput& in) {
    Setup st;
    std::unique_ptr<Scenario> cfg;
    if (!in.config.empty()) cfg = std::make_unique<Scenario>(load_scenario(in.config));
    std::vector<LogMeta> meta;
    st.format = in.format;
    double header_t1 = 0.0;  // a psins log's sampling interval
    if (in.format != LogFormat::imu_text && in.log != "-") {
        LogSpec probe_spec;
        probe_spec.format = in.format;
        probe_spec.t1_s = 1.0;
        const LogTicks probe(in.log, probe_spec);  // comments and header only
        meta = probe.metadata();
        st.format = probe.format();
        if (const PsinsHeader* h = probe.psins()) header_t1 = 1e-3 * h->interval_ms;
    }
    const LogMeta* t1 = find_meta(meta, "t1_s");
    if (cfg) {
        st.t1_s = cfg->timing.sample_period_s;
        st.axes.rates = cfg->imu.rates;  // the log's own axes: the noise is per sensor axis
        if (t1 != nullptr && std::abs(meta_number(in.log, *t1) / st.t1_s - 1.0) > 1e-9)
            throw InputError(in.log + ":" + std::to_string(t1->line) + ": t1_s = " + t1->value +
                             ": the configuration's timing.t1_s is " + num(st.t1_s) + " s");
    } else if (t1 != nullptr) {
        st.t1_s = meta_number(in.log, *t1);
    } else if (header_t1 > 0.0) {
        st.t1_s = header_t1;
    } else {
        throw InputError(in.log +
                         ": the sampling period is unknown: give --config FILE (its timing.t1_s) "
                         "or a '# t1_s = ...' line in the log");
    }
    if (st.format == LogFormat::automatic)
        throw InputError(in.log +
                         ": give --data-format for standard input (counts, increments "
                         "or imu-text) and --config FILE");
    const LogMeta* gw = find_meta(meta, "gyro_pulse_rad");
    const LogMeta* aw = find_meta(meta, "accel_pulse_mps");
    if (gw != nullptr && aw != nullptr) {
        st.weights << meta_number(in.log, *gw), 0, 0, meta_number(in.log, *aw), 0, 0;
        st.weight_source = "metadata";
    } else if (cfg && st.format == LogFormat::counts) {
        st.weights << cfg->pulses.gyro_rad, 0, 0, cfg->pulses.accel_mps, 0, 0;
        st.weight_source = "configuration";
    }
    st.weights.segment<2>(1).setConstant(st.weights[0]);
    st.weights.segment<2>(4).setConstant(st.weights[3]);
    if (st.format == LogFormat::counts && st.weights[0] == 0.0)
        throw InputError(in.log +
                         ": a counts log needs its pulse weights: '# gyro_pulse_rad' and "
                         "'# accel_pulse_mps' lines or --config FILE");
    if (st.format == LogFormat::imu_text && !cfg)
        throw InputError(in.log + ": an imu-text log needs --config FILE (timing.t1_s, [imu])");
    return st;
}

// Feeds the window's ticks; returns the time of the last tick read (the log's end, or the
// first tick past the window).
double read_window(const NoiseInput& in, const Setup& st, Accumulators& a) {
    LogSpec spec;
    spec.format = st.format;
    spec.t1_s = st.t1_s;
    spec.pulses = {st.weights[0], st.weights[3]};
    spec.rates = st.axes.rates;  // the log's own axes: the noise is per sensor axis
    LogTicks r(in.log, spec);
    LogTick tick;
    double t = 0.0;
    while (r.next(tick)) {
        t = static_cast<double>(tick.index) * st.t1_s;
        if (t <= in.from_s + 1e-9 * st.t1_s) continue;
        if (t > in.to_s + 1e-9 * st.t1_s) break;
        a.add(tick.increment);
    }
    return t;
}

void check_window(const NoiseInput& in, double end_s, long ticks, double t1) {
    if (in.from_s < 0 || !(in.to_s > in.from_s))
        throw InputError("noise: --from " + num(in.from_s) + " --to " + num(in.to_s) +
                         ": expected 0 <= from < to (s after the start of the record)");
    if (std::isfinite(in.to_s) && in.to_s > end_s + 1e-9 * t1)
        throw InputError(in.log + ": --to " + num(in.to_s) + " s is beyond the record's end at " +
                         num(end_s) + " s");
    if (ticks < 100)
        throw InputError(in.log + ": the window (" + num(in.from_s) + ", " +
                         num(std::min(in.to_s, end_s)) + "] s holds " + std::to_string(ticks) +
                         " ticks: expected at least 100 for an Allan deviation");
}

}  // namespace

namespace {

// --window auto: a first pass through the whole window with the static checks of `align`, and
// the longest static stretch of it as the window (s after the record's start).
NoiseInput auto_window(const NoiseInput& in, const Setup& st) {
    if (in.config.empty())
        throw InputError(
            "noise: --window auto needs --config FILE: the static checks compare "
            "the readings with the site's gravity and Earth rate");
    if (in.log == "-")
        throw InputError("noise: --window auto reads the log twice: give the log as a file");
    const Scenario cfg = load_scenario(in.config);
    LogSpec spec;
    spec.format = st.format;
    spec.t1_s = st.t1_s;
    spec.pulses = {st.weights[0], st.weights[3]};
    spec.rates = cfg.imu.rates;
    LogTicks r(in.log, spec);
    LogChecker pre(cfg.config(), file_log_check_thresholds());
    pre.find_glitches();
    LogTick tick;
    long rows = 0;
    Array6 base = Array6::Zero();  // the readings at the window's start
    while (r.next(tick)) {
        const double t = static_cast<double>(tick.index) * st.t1_s;
        if (t <= in.from_s + 1e-9 * st.t1_s) {
            base = tick.cumulative;
            continue;
        }
        if (t > in.to_s + 1e-9 * st.t1_s) break;
        pre.add(tick.cumulative - base, t);
        ++rows;
    }
    if (const auto g = pre.worst_glitch())
        throw InputError(in.log + ": --window auto: " + g->message +
                         "; repair the row, or give the static stretch with --from/--to");
    const auto stretch = pre.longest_static_stretch(kAutoWindowMin_s);
    if (!stretch) {
        const LogCheckResult c = pre.finish();
        const LogFinding* worst = c.worst_refusal();
        throw InputError(in.log + ": --window auto: the window (" + std::to_string(rows) +
                         " rows) has no stretch of at least " + num(kAutoWindowMin_s) +
                         " s free of refused motion" +
                         (worst != nullptr ? " (worst: " + worst->message + ")" : "") +
                         "; give the static stretch with --from/--to");
    }
    NoiseInput w = in;  // the checker's ticks count from the window's start; (from, to]
    w.from_s = in.from_s + static_cast<double>(stretch->first_tick - 1) * st.t1_s;
    w.to_s = in.from_s + static_cast<double>(stretch->last_tick) * st.t1_s;
    w.auto_window = false;
    return w;
}

}  // namespace

NoiseReport measure_noise(const NoiseInput& given) {
    const Setup st = setup_of(given);
    const NoiseInput in = given.auto_window ? auto_window(given, st) : given;
    if (in.from_s < 0 || !(in.to_s > in.from_s)) check_window(in, 0.0, 0, st.t1_s);
    Accumulators a(st.t1_s);
    const double end_s = read_window(in, st, a);
    check_window(in, end_s, a.ticks, st.t1_s);
    NoiseReport r;
    r.log = in.log;
    r.format = log_format_name(st.format);
    r.t1_s = st.t1_s;
    r.ticks = a.ticks;
    r.from_s = in.from_s;
    r.to_s = in.from_s + static_cast<double>(a.ticks) * st.t1_s;
    r.window = given.auto_window                                   ? "auto"
               : (given.from_s > 0.0 || std::isfinite(given.to_s)) ? "given"
                                                                   : "whole";
    r.pulse_weight_source = st.weight_source;
    for (int c = 0; c < 6; ++c) {
        NoiseFitOptions o;
        o.quantum = st.weights[c];
        if (o.quantum == 0.0) {
            o.quantum = detect_quantum(a.prefix[c]);
            if (o.quantum > 0) r.pulse_weight_source = "detected";
        }
        r.pulse_weight[c] = o.quantum;
        r.curves.push_back(a.acc[c].curve());
        r.fits.push_back(fit_noise(r.curves.back(), o));
    }
    for (int c = 0; c < 6; ++c) {
        const std::string ch = std::string(c < 3 ? "gyro " : "accelerometer ") + kAxes[c % 3];
        const NoiseFit& f = r.fits[c];
        if (!f.fitted)
            r.warnings.push_back(ch +
                                 ": the record is too short for a fit (less than a decade of "
                                 "cluster times in its first third)");
        else if (!f.fits_model)
            r.warnings.push_back(ch + ": the noise model does not fit (chi2/dof " +
                                 num(f.chi2_per_dof) +
                                 " > 3): motion or vibration in the record? choose a static "
                                 "window with --from/--to");
    }
    return r;
}

}  // namespace sinsalign::io

namespace sinsalign::io {

namespace {

constexpr double kMicroG = 9.80665e-6;  // m/s² per µg

// Factors from SI to the user's units, per triad: white, GM σ, K, Q.
struct Units {
    double white, bias, walk, quant;
};
Units units_of(bool gyro) {
    if (gyro)
        return {60.0 / kRadPerDeg, 1.0 / kRadpsPerDegph, 60.0 / kRadpsPerDegph,
                1.0 / kRadPerArcsec};
    return {60.0, 1.0, 60.0, 1.0};
}

ordered_json triple(const NoiseReport& r, int first, double (*get)(const NoiseFit&), double scale,
                    bool null_when_zero) {
    ordered_json a = ordered_json::array();
    for (int c = first; c < first + 3; ++c) {
        const double v = get(r.fits[c]);
        if (!r.fits[c].fitted || (null_when_zero && v == 0.0))
            a.push_back(nullptr);
        else
            a.push_back(v * scale);
    }
    return a;
}

ordered_json curves_json(const NoiseReport& r, int first, double scale) {
    ordered_json j;
    j["tau_s"] = r.curves[first].tau_s;
    ordered_json adev, model, edf;
    for (int c = first; c < first + 3; ++c) {
        std::vector<double> a, m;
        for (std::size_t i = 0; i < r.curves[c].tau_s.size(); ++i) {
            a.push_back(std::sqrt(r.curves[c].avar[i]) * scale);
            m.push_back(r.fits[c].fitted
                            ? std::sqrt(noise_model_avar(r.fits[c], r.curves[c].tau_s[i])) * scale
                            : 0.0);
        }
        adev[kAxes[c - first]] = a;
        model[kAxes[c - first]] = m;
        edf[kAxes[c - first]] = r.curves[c].edf;
    }
    j["adev"] = adev;
    j["model_adev"] = model;
    j["edf"] = edf;
    return j;
}

ordered_json fit_details(const NoiseReport& r, int first) {
    ordered_json j = {{"model", ordered_json::array()},
                      {"fit_from_s", ordered_json::array()},
                      {"fit_to_s", ordered_json::array()},
                      {"chi2_per_dof", ordered_json::array()},
                      {"fits_model", ordered_json::array()}};
    for (int c = first; c < first + 3; ++c) {
        const NoiseFit& f = r.fits[c];
        j["model"].push_back(f.fitted ? ordered_json(f.model) : ordered_json(nullptr));
        j["fit_from_s"].push_back(f.from_s);
        j["fit_to_s"].push_back(f.to_s);
        j["chi2_per_dof"].push_back(f.chi2_per_dof);
        j["fits_model"].push_back(f.fitted && f.fits_model);
    }
    return j;
}

ordered_json triad_json(const NoiseReport& r, bool gyro) {
    const int f = gyro ? 0 : 3;
    const Units u = units_of(gyro);
    const std::string w = gyro ? "arw_deg_rth" : "vrw_mps_rth";
    const std::string b = gyro ? "bias_instability_degph" : "bias_instability_mps2";
    const std::string k = gyro ? "rate_random_walk_degph_rth" : "acceleration_random_walk_mps2_rth";
    const std::string q = gyro ? "quantization_arcsec" : "quantization_mps";
    const std::string m = gyro ? "allan_minimum_degph" : "allan_minimum_mps2";
    ordered_json j;
    j[w] = triple(
        r, f, [](const NoiseFit& x) { return x.white; }, u.white, true);
    j[w.substr(0, 3) + "_sigma" + w.substr(3)] = triple(
        r, f, [](const NoiseFit& x) { return x.white_sigma; }, u.white, true);
    j[b] = triple(
        r, f, [](const NoiseFit& x) { return x.gm_sigma; }, u.bias, true);
    j["bias_instability_sigma" + b.substr(16)] = triple(
        r, f, [](const NoiseFit& x) { return x.gm_sigma_sigma; }, u.bias, true);
    j["bias_correlation_s"] = triple(
        r, f, [](const NoiseFit& x) { return x.gm_correlation_s; }, 1.0, true);
    j[k] = triple(
        r, f, [](const NoiseFit& x) { return x.random_walk; }, u.walk, true);
    j[q] = triple(
        r, f, [](const NoiseFit& x) { return x.quantization; }, u.quant, false);
    j[gyro ? "pulse_weight_arcsec" : "pulse_weight_mps"] = {r.pulse_weight[f] * u.quant,
                                                            r.pulse_weight[f + 1] * u.quant,
                                                            r.pulse_weight[f + 2] * u.quant};
    j[m] = triple(
        r, f, [](const NoiseFit& x) { return x.allan_min; }, u.bias, false);
    j["allan_minimum_tau_s"] = triple(
        r, f, [](const NoiseFit& x) { return x.allan_min_tau_s; }, 1.0, false);
    const ordered_json details = fit_details(r, f);
    for (const auto& [key, v] : details.items()) j[key] = v;
    j["curves"] = curves_json(r, f, u.bias);
    return j;
}

}  // namespace

KalmanFromNoise kalman_from_noise(const NoiseReport& r) {
    KalmanFromNoise k;
    const double record_s = static_cast<double>(r.ticks) * r.t1_s;
    const auto triad = [&](int first, double& white, double& bias, double& tau) {
        double k_max = 0.0;
        for (int c = first; c < first + 3; ++c) {
            const NoiseFit& f = r.fits[c];
            if (!f.fitted) continue;
            white = std::max(white, f.white);
            if (f.gm_sigma > bias) bias = f.gm_sigma, tau = f.gm_correlation_s;
            k_max = std::max(k_max, f.random_walk);
        }
        if (bias == 0.0 && k_max > 0.0) bias = k_max * std::sqrt(record_s / 2.0), tau = record_s;
    };
    triad(0, k.gyro_arw_deg_rth, k.gyro_bias_instability_degph, k.gyro_bias_correlation_s);
    triad(3, k.accel_vrw_mps_rth, k.accel_bias_instability_mps2, k.accel_bias_correlation_s);
    k.gyro_arw_deg_rth *= 60.0 / kRadPerDeg;
    k.gyro_bias_instability_degph /= kRadpsPerDegph;
    k.accel_vrw_mps_rth *= 60.0;
    return k;
}

std::string kalman_toml(const NoiseReport& r) {
    const KalmanFromNoise k = kalman_from_noise(r);
    std::string s = "[kalman]\n# From `sinsalign noise " + r.log + "`, " + num(r.from_s) + " to " +
                    num(r.to_s) +
                    " s (docs/noise.md): per triad the largest of the\n# three axes; a bias seen "
                    "only as a rate random walk K is the Gauss-Markov sigma = K sqrt(L/2),\n"
                    "# tau = L (L the record).\n";
    s += "gyro_arw_deg_rth = " + num(k.gyro_arw_deg_rth) + "\n";
    s += "accel_vrw_mps_rth = " + num(k.accel_vrw_mps_rth) + "\n";
    s += "gyro_bias_instability_degph = " + num(k.gyro_bias_instability_degph) + "\n";
    s += "gyro_bias_correlation_s = " + num(k.gyro_bias_correlation_s) + "\n";
    s += "accel_bias_instability_mps2 = " + num(k.accel_bias_instability_mps2) + "\n";
    s += "accel_bias_correlation_s = " + num(k.accel_bias_correlation_s) + "\n";
    return s;
}

ordered_json noise_json(const NoiseReport& r) {
    ordered_json j;
    add_document_header(j);
    j["command"] = "noise";
    j["log_file"] = r.log;
    j["format"] = r.format;
    j["t1_s"] = r.t1_s;
    j["ticks"] = r.ticks;
    j["window"] = {{"from_s", r.from_s}, {"to_s", r.to_s}, {"chosen", r.window}};
    j["pulse_weight_source"] = r.pulse_weight_source;
    j["gyro"] = triad_json(r, true);
    j["accel"] = triad_json(r, false);
    const KalmanFromNoise k = kalman_from_noise(r);
    j["kalman"] = {{"gyro_arw_deg_rth", k.gyro_arw_deg_rth},
                   {"accel_vrw_mps_rth", k.accel_vrw_mps_rth},
                   {"gyro_bias_instability_degph", k.gyro_bias_instability_degph},
                   {"gyro_bias_correlation_s", k.gyro_bias_correlation_s},
                   {"accel_bias_instability_mps2", k.accel_bias_instability_mps2},
                   {"accel_bias_correlation_s", k.accel_bias_correlation_s}};
    j["warnings"] = r.warnings;
    return j;
}

}  // namespace sinsalign::io

namespace sinsalign::io {

namespace {

std::string pm(double v, double s, const char* unit) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.4g ± %.2g %s", v, s, unit);
    return buf;
}

std::string bias_text(const NoiseFit& f, bool gyro) {
    if (f.gm_sigma == 0.0) return "-";
    const Units u = units_of(gyro);
    std::string s = pm(f.gm_sigma * u.bias, f.gm_sigma_sigma * u.bias, gyro ? "deg/h" : "m/s^2");
    char buf[64];
    std::snprintf(buf, sizeof buf, ", tau %.3g s", f.gm_correlation_s);
    return s + buf;
}

void print_channel(std::ostream& os, const NoiseReport& r, int c) {
    const bool gyro = c < 3;
    const NoiseFit& f = r.fits[c];
    const Units u = units_of(gyro);
    char buf[640];
    const std::string name = std::string(gyro ? "gyro " : "accel ") + kAxes[c % 3];
    if (!f.fitted) {
        std::snprintf(buf, sizeof buf, "%-8s  not fitted (too short a record)\n", name.c_str());
        os << buf;
        return;
    }
    std::string white =
        f.white > 0 ? pm(f.white * u.white, f.white_sigma * u.white, gyro ? "deg/rh" : "m/s/rh")
                    : std::string("not seen (hidden by other terms)");
    if (!gyro && f.white > 0) {
        char g[48];
        std::snprintf(g, sizeof g, " (%.3g ug/rHz)", f.white / kMicroG);
        white += g;
    }
    char walk[48] = "-", quant[48];
    if (f.random_walk > 0)
        std::snprintf(walk, sizeof walk, "%.3g %s", f.random_walk * u.walk,
                      gyro ? "deg/h/rh" : "m/s^2/rh");
    std::snprintf(quant, sizeof quant, "%.3g %s", f.quantization * u.quant, gyro ? "\"" : "m/s");
    std::snprintf(buf, sizeof buf,
                  "%-8s  %-38s %-36s %-18s %-12s %-9s %.3g-%.3g s %5.2f%s  %.4g at %.3g s\n",
                  name.c_str(), white.c_str(), bias_text(f, gyro).c_str(), walk, quant,
                  f.model.c_str(), f.from_s, f.to_s, f.chi2_per_dof, f.fits_model ? "" : " (!)",
                  f.allan_min * u.bias, f.allan_min_tau_s);
    os << buf;
}

}  // namespace

void print_noise_table(std::ostream& os, const NoiseReport& r) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "Noise of %s (%s): %ld ticks of %.6g s, %.6g to %.6g s; pulse weights %.4g\", "
                  "%.4g m/s (%s)\n",
                  r.log.c_str(), r.format.c_str(), r.ticks, r.t1_s, r.from_s, r.to_s,
                  r.pulse_weight[0] / kRadPerArcsec, r.pulse_weight[3],
                  r.pulse_weight_source.empty() ? "none" : r.pulse_weight_source.c_str());
    os << buf;
    std::snprintf(buf, sizeof buf, "%-8s  %-38s %-36s %-18s %-12s %-9s %-16s %s\n", "channel",
                  "white noise: ARW / VRW (N)", "bias instability (Gauss-Markov)",
                  "rate random walk", "angle noise", "model", "fit range chi2", "Allan minimum");
    os << buf;
    for (int c = 0; c < 6; ++c) print_channel(os, r, c);
    const KalmanFromNoise k = kalman_from_noise(r);
    std::snprintf(buf, sizeof buf,
                  "[kalman] from this record (init --noise-from): gyro_arw_deg_rth %.4g, "
                  "accel_vrw_mps_rth %.4g, gyro_bias_instability_degph %.4g (tau %.3g s), "
                  "accel_bias_instability_mps2 %.4g (tau %.3g s)\n",
                  k.gyro_arw_deg_rth, k.accel_vrw_mps_rth, k.gyro_bias_instability_degph,
                  k.gyro_bias_correlation_s, k.accel_bias_instability_mps2,
                  k.accel_bias_correlation_s);
    os << buf;
}

void write_noise_csv(std::ostream& os, const NoiseReport& r) {
    os << "tau_s";
    for (const char* what : {"adev", "model"})
        for (int c = 0; c < 6; ++c)
            os << ',' << what << (c < 3 ? "_gyro_" : "_accel_") << kAxes[c % 3]
               << (c < 3 ? "_degph" : "_mps2");
    os << '\n';
    char buf[64];
    for (std::size_t i = 0; i < r.curves[0].tau_s.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%.10g", r.curves[0].tau_s[i]);
        os << buf;
        for (int pass = 0; pass < 2; ++pass)
            for (int c = 0; c < 6; ++c) {
                const double scale = units_of(c < 3).bias;
                const double t = r.curves[c].tau_s[i];
                const double v = pass == 0          ? r.curves[c].avar[i]
                                 : r.fits[c].fitted ? noise_model_avar(r.fits[c], t)
                                                    : 0.0;
                std::snprintf(buf, sizeof buf, ",%.10g", std::sqrt(v) * scale);
                os << buf;
            }
        os << '\n';
    }
}

}  // namespace sinsalign::io
