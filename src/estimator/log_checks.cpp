#include "sinsalign/estimator/log_checks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sinsalign/core/text.hpp"
#include "sinsalign/core/units.hpp"

namespace sinsalign {

namespace {

using namespace units;

std::string num(const char* f, double v) { return format_number(f, v); }

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    const std::size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
    const double hi = v[m];
    if (v.size() % 2 == 1) return hi;
    const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
    return 0.5 * (lo + hi);
}

Vec3 median3(const std::vector<Vec3>& v) {
    Vec3 m;
    for (int i = 0; i < 3; ++i) {
        std::vector<double> c;
        c.reserve(v.size());
        for (const Vec3& x : v) c.push_back(x[i]);
        m[i] = median(std::move(c));
    }
    return m;
}

double angle_between(const Vec3& a, const Vec3& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

constexpr double kArcsec = 1.0 / kRadPerArcsec;

}  // namespace

const char* severity_name(Severity s) {
    switch (s) {
        case Severity::warning:
            return "warning";
        case Severity::refusal:
            return "refusal";
        case Severity::note:
            break;
    }
    return "note";
}

bool LogCheckResult::refused() const {
    return std::any_of(findings.begin(), findings.end(),
                       [](const LogFinding& f) { return f.severity == Severity::refusal; });
}

LogChecker::LogChecker(const AlignmentConfig& config, LogCheckThresholds th)
    : config_(config), th_(th) {
    per_window_ = std::max(1L, std::lround(th_.window_s / config_.timing.t1_s));
}

void LogChecker::add(const Array6& cumulative, double log_time_s) {
    if (n_ == 0) first_log_time_ = log_time_s;
    ++n_;
    // sums relative to the reading before the window: small numbers, no loss of digits
    if (in_window_ == 0) {
        sum_.setZero();
        sum_tick_ = 0.0;
    }
    sum_ +=
        cumulative - (windows_.empty() ? Array6::Zero().eval() : windows_.back().end_cumulative);
    sum_tick_ += static_cast<double>(n_);
    ++in_window_;
    last_ = cumulative;
    last_log_time_ = log_time_s;
    if (in_window_ == per_window_) close_window();
}

void LogChecker::close_window() {
    Window w;
    const Array6 base = windows_.empty() ? Array6::Zero().eval() : windows_.back().end_cumulative;
    w.mean_cumulative = base + sum_ / static_cast<double>(in_window_);
    w.mean_tick = sum_tick_ / static_cast<double>(in_window_);
    w.end_cumulative = last_;
    w.end_log_time_s = last_log_time_;
    w.ticks = in_window_;
    windows_.push_back(w);
    in_window_ = 0;
}

LogCheckResult LogChecker::finish() const {
    LogCheckResult r;
    const double t1 = config_.timing.t1_s;
    const Site site = config_.site();
    r.ticks = n_;
    r.duration_s = static_cast<double>(n_) * t1;
    r.windows = static_cast<long>(windows_.size());
    r.window_s = static_cast<double>(per_window_) * t1;
    r.site_g_mps2 = site.g_mps2;
    r.earth_rate_radps = config_.earth.omega_radps;
    r.latitude_site_rad = config_.latitude_rad;
    if (n_ == 0) return r;
    const double d = r.duration_s;
    const Vec3 omega = last_.head<3>().matrix() / d;
    const Vec3 f = last_.tail<3>().matrix() / d;
    r.mean_rate_radps = omega;
    r.mean_specific_force_mps2 = f;
    r.rate_norm_radps = omega.norm();
    r.specific_force_norm_mps2 = f.norm();

    // The record's own uncertainty of the means: the windows' integrals less the mean times
    // their length. A zero-mean oscillation's integral over any stretch is bounded by the same
    // constant (max), a random walk grows with the root of the length (root of the sum of
    // squares); either divided by the whole duration bounds the error of the mean.
    double max_g = 0.0, sq_g = 0.0, max_a = 0.0, sq_a = 0.0;
    Array6 start = Array6::Zero();
    const auto integral = [&](const Array6& end, long ticks) {
        const double len = static_cast<double>(ticks) * t1;
        const Vec3 ig = (end - start).head<3>().matrix() - omega * len;
        const Vec3 ia = (end - start).tail<3>().matrix() - f * len;
        max_g = std::max(max_g, ig.norm());
        max_a = std::max(max_a, ia.norm());
        sq_g += ig.squaredNorm();
        sq_a += ia.squaredNorm();
        start = end;
    };
    for (const Window& w : windows_) integral(w.end_cumulative, w.ticks);
    if (in_window_ > 0) integral(last_, in_window_);
    r.rate_uncertainty_radps = std::max(max_g, std::sqrt(sq_g)) / d;
    r.specific_force_uncertainty_mps2 = std::max(max_a, std::sqrt(sq_a)) / d;

    const auto add = [&](Severity s, const char* code, std::string msg, double value,
                         double threshold) {
        LogFinding x;
        x.severity = s;
        x.code = code;
        x.message = std::move(msg);
        x.value = value;
        x.threshold = threshold;
        r.findings.push_back(std::move(x));
        return &r.findings.back();
    };

    // --- a static pad at the site ---------------------------------------------------------
    r.physics_checked = r.windows >= 2;
    if (!r.physics_checked) {
        add(Severity::note, "short_record",
            "the record is " + num("%.6g", d) + " s long, shorter than 2 windows of " +
                num("%.6g", th_.window_s) +
                " s: its means cannot be told from the sensors' oscillations, no physics checks",
            d, 2.0 * th_.window_s);
    } else {
        const double dg = r.specific_force_norm_mps2 - r.site_g_mps2;
        const double excess = std::abs(dg) - r.specific_force_uncertainty_mps2;
        const std::string what =
            "mean specific force |f| = " + num("%.6f", r.specific_force_norm_mps2) +
            " m/s^2, the site's g = " + num("%.6f", r.site_g_mps2) +
            " m/s^2 (site.latitude_deg = " + num("%.6g", rad_to_deg(config_.latitude_rad)) +
            "): off by " + num("%+.4f", dg) + " m/s^2 (record uncertainty " +
            num("%.2g", r.specific_force_uncertainty_mps2) + ")";
        if (excess > th_.gravity_refuse_mps2)
            add(Severity::refusal, "gravity",
                what + ", beyond " + num("%g", th_.gravity_refuse_mps2) +
                    " m/s^2: not a static pad, or other pulse weights (accel.quantum_mps)",
                dg, th_.gravity_refuse_mps2);
        else if (excess > th_.gravity_warn_mps2)
            add(Severity::warning, "gravity",
                what + ", beyond " + num("%g", th_.gravity_warn_mps2) +
                    " m/s^2: more than an accelerometer bias; is the pad static?",
                dg, th_.gravity_warn_mps2);

        const double rel = r.rate_norm_radps / r.earth_rate_radps - 1.0;
        const double rel_u = r.rate_uncertainty_radps / r.earth_rate_radps;
        r.latitude_conclusive = std::abs(rel) + rel_u <= th_.earth_rate_rel;
        if (std::abs(rel) - rel_u > th_.earth_rate_rel)
            add(Severity::warning, "earth_rate",
                "mean rate |omega| = " + num("%.4f", radps_to_degph(r.rate_norm_radps)) +
                    " deg/h, the Earth rate is " + num("%.4f", radps_to_degph(r.earth_rate_radps)) +
                    " deg/h: off by " + num("%+.1f", 100.0 * rel) + " % (beyond " +
                    num("%g", 100.0 * th_.earth_rate_rel) +
                    " %): not a static pad, or gyro drifts of this size; the latitude cannot be "
                    "judged",
                rel, th_.earth_rate_rel);

        if (r.rate_norm_radps > 0.0 && r.specific_force_norm_mps2 > 0.0) {
            const double s = std::clamp(
                omega.dot(f) / (r.rate_norm_radps * r.specific_force_norm_mps2), -1.0, 1.0);
            const double geodetic = std::asin(s);
            double phi = geodetic;  // geocentric: φ + 0.5 e² sin 2φ = geodetic
            for (int i = 0; i < 6; ++i)
                phi = geodetic - 0.5 * config_.earth.eccentricity_sq * std::sin(2.0 * phi);
            r.latitude_measured_rad = phi;
            r.latitude_uncertainty_rad =
                r.rate_uncertainty_radps / r.rate_norm_radps +
                r.specific_force_uncertainty_mps2 / r.specific_force_norm_mps2;
            const double dl = rad_to_deg(phi - config_.latitude_rad);
            const double excess_l = std::abs(dl) - rad_to_deg(r.latitude_uncertainty_rad);
            const std::string lat =
                "the Earth rate the gyros measure gives latitude " + num("%.3f", rad_to_deg(phi)) +
                " deg (geocentric, from sin(lat) = (omega.f)/(|omega||f|)), the configuration's "
                "site.latitude_deg = " +
                num("%.6g", rad_to_deg(config_.latitude_rad)) + ": off by " + num("%+.3f", dl) +
                " deg";
            if (r.latitude_conclusive && excess_l > th_.latitude_refuse_deg)
                add(Severity::refusal, "latitude",
                    lat + ", beyond " + num("%g", th_.latitude_refuse_deg) +
                        " deg: the log is not of a static pad at this latitude",
                    dl, th_.latitude_refuse_deg);
            else if (excess_l > th_.latitude_warn_deg)
                add(Severity::warning, "latitude",
                    lat + ", beyond " + num("%g", th_.latitude_warn_deg) + " deg" +
                        (r.latitude_conclusive
                             ? ""
                             : " (not conclusive: |omega| is not the Earth rate)"),
                    dl, th_.latitude_warn_deg);
        }
    }

    // --- motion during the record -----------------------------------------------------------
    std::vector<const Window*> full;
    for (const Window& w : windows_)
        if (w.ticks == per_window_) full.push_back(&w);
    if (full.size() < 3) return r;
    const std::size_t nb = full.size() - 1;
    std::vector<Vec3> turn(nb), force(nb);
    for (std::size_t k = 0; k < nb; ++k) {
        const Array6 delta = full[k + 1]->mean_cumulative - full[k]->mean_cumulative;
        const double dt = (full[k + 1]->mean_tick - full[k]->mean_tick) * t1;
        turn[k] = delta.head<3>().matrix() - omega * dt;
        force[k] = delta.tail<3>().matrix() / dt;
    }
    const Vec3 turn_med = median3(turn);
    const Vec3 force_med = median3(force);
    std::vector<Vec3> dev(nb);
    std::vector<double> turn_a(nb), tilt_a(nb), force_a(nb);
    r.samples.resize(nb);
    for (std::size_t k = 0; k < nb; ++k) {
        dev[k] = turn[k] - turn_med;
        turn_a[k] = dev[k].norm() * kArcsec;
        tilt_a[k] = angle_between(force[k], force_med) * kArcsec;
        force_a[k] = force[k].norm() - force_med.norm();
        MotionSample& m = r.samples[k];
        m.t_s = static_cast<double>(k + 1) * static_cast<double>(per_window_) * t1;
        m.turn_arcsec = turn_a[k];
        m.tilt_arcsec = tilt_a[k];
        m.force_mps2 = force_a[k];
    }
    std::vector<double> force_abs(nb);
    for (std::size_t k = 0; k < nb; ++k) force_abs[k] = std::abs(force_a[k]);
    r.turn_median_arcsec = median(turn_a);
    r.tilt_median_arcsec = median(tilt_a);
    r.force_median_mps2 = median(force_abs);
    r.turn_threshold_arcsec =
        std::max(th_.turn_floor_arcsec, th_.motion_factor * r.turn_median_arcsec);
    r.tilt_threshold_arcsec =
        std::max(th_.tilt_floor_arcsec, th_.motion_factor * r.tilt_median_arcsec);
    r.force_threshold_mps2 =
        std::max(th_.force_floor_mps2, th_.motion_factor * r.force_median_mps2);

    const double L = static_cast<double>(per_window_) * t1;
    const auto log_time_at = [&](std::size_t k, double t) {
        return full[k]->end_log_time_s + (t - r.samples[k].t_s);
    };
    // Each run of boundaries above the threshold is one event, at its largest boundary.
    const auto events = [&](const std::vector<double>& v, double threshold, auto&& report) {
        std::size_t k = 0;
        while (k < nb) {
            if (v[k] <= threshold) {
                ++k;
                continue;
            }
            std::size_t best = k;
            while (k < nb && v[k] > threshold) {
                if (v[k] > v[best]) best = k;
                ++k;
            }
            report(best);
        }
    };
    events(turn_a, r.turn_threshold_arcsec, [&](std::size_t k) {
        // A step at τ between boundaries k and k+1 shows as (1 - x/L) of it at k and x/L at
        // k + 1 (x = τ - t_k): the neighbours' shares along the turn's axis locate it.
        const Vec3 u = dev[k].normalized();
        const double dk = dev[k].dot(u);
        const double prev = k > 0 ? std::max(0.0, dev[k - 1].dot(u)) : 0.0;
        const double next = k + 1 < nb ? std::max(0.0, dev[k + 1].dot(u)) : 0.0;
        double t = r.samples[k].t_s;
        Vec3 total = dev[k];
        if (next >= prev && next > 0.0) {
            t += L * next / (dk + next);
            total += dev[k + 1];
        } else if (prev > 0.0) {
            t -= L * prev / (dk + prev);
            total += dev[k - 1];
        }
        const double size = total.norm() * kArcsec;
        LogFinding* x = add(Severity::warning, "turn",
                            "motion during the record: a turn of " + num("%.1f", size) +
                                " arcsec at t = " + num("%.1f", t) + " s (log time " +
                                num("%.3f", log_time_at(k, t)) + " s), above " +
                                num("%.3g", r.turn_threshold_arcsec) + " arcsec (max of " +
                                num("%g", th_.turn_floor_arcsec) + " and " +
                                num("%g", th_.motion_factor) + " x the record's median " +
                                num("%.2g", r.turn_median_arcsec) + "); the launcher moved",
                            size, r.turn_threshold_arcsec);
        x->t_s = t;
        x->log_time_s = log_time_at(k, t);
    });
    events(tilt_a, r.tilt_threshold_arcsec, [&](std::size_t k) {
        const double t = r.samples[k].t_s;
        LogFinding* x = add(Severity::warning, "tilt",
                            "motion during the record: the specific force turns by " +
                                num("%.1f", tilt_a[k]) + " arcsec around t = " + num("%.1f", t) +
                                " s (log time " + num("%.3f", log_time_at(k, t)) + " s), above " +
                                num("%.3g", r.tilt_threshold_arcsec) + " arcsec",
                            tilt_a[k], r.tilt_threshold_arcsec);
        x->t_s = t;
        x->log_time_s = log_time_at(k, t);
    });
    events(force_abs, r.force_threshold_mps2, [&](std::size_t k) {
        const double t = r.samples[k].t_s;
        LogFinding* x = add(Severity::warning, "force",
                            "motion during the record: the specific force changes by " +
                                num("%+.4f", force_a[k]) + " m/s^2 around t = " + num("%.1f", t) +
                                " s (log time " + num("%.3f", log_time_at(k, t)) + " s), above " +
                                num("%.3g", r.force_threshold_mps2) + " m/s^2",
                            force_a[k], r.force_threshold_mps2);
        x->t_s = t;
        x->log_time_s = log_time_at(k, t);
    });
    return r;
}

}  // namespace sinsalign
