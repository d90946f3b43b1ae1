#include "sinsalign/alignment.hpp"

#include <cmath>

namespace sinsalign {

namespace {
long step_at(double t_s, double step_s) {
    return std::lround(std::ceil(t_s / step_s - 1e-9));
}
}  // namespace

Aligner::Aligner(const Scenario& s)
    : sc_(s),
      site_(s.site()),
      filters_(design_seed_filters(s.filters, s.timing.t1_s, s.timing.t_s)),
      pre_(filters_, s.timing, s.observer.filter_start_s),
      gains_(design_observer_gains(s.observer, site_.g_mps2)),
      f_chi_(filters_.chi) {
    for (int i = 0; i < 3; ++i) {
        weights_[i] = s.gyro.quantum;
        weights_[3 + i] = s.accel.quantum;
    }
    const double t = s.timing.t_s;
    coarse_from_step_ = step_at(s.observer.coarse_from_s, t);
    start_step_ = step_at(s.observer.start_s, t);
    average_from_step_ = step_at(s.timing.average_from_s, t);
}

void Aligner::record_history(std::vector<HistoryRow>* out) {
    history_ = out;
    if (out != nullptr) out->reserve(out->size() + static_cast<size_t>(sc_.timing.ticks_t()) + 1);
}

bool Aligner::tick(const PulseCounts& counts) noexcept {
    Array6 cum;
    for (int i = 0; i < 6; ++i) cum[i] = static_cast<double>(counts[static_cast<size_t>(i)]) * weights_[i];
    return tick(cum);
}

bool Aligner::tick(const Array6& cumulative) noexcept {
    if (!pre_.tick(cumulative)) return false;
    t_step();
    return true;
}

void Aligner::start_observers() noexcept {
    const Array6& m = coarse_mean_.mean();
    coarse_ = analytic_alignment(site_, m.tail<3>().matrix(), m.head<3>().matrix());
    const Vec3& b = coarse_.beta_rad;
    level_.start(site_, turn_z(b.z()) * turn_x(b.x()), coarse_.delta_ay0_mps2);
    azimuth_.start(site_, turn_y(b.y()),
                   Eigen::Vector2d(coarse_.eps3_radps.x(), coarse_.eps3_radps.y()));
    observing_ = true;
}

void Aligner::t_step() noexcept {
    const long n = pre_.steps();
    const Array6& r = pre_.rate();
    if (!observing_) {
        if (n > coarse_from_step_) coarse_mean_.add(pre_.rate_raw());
        if (n >= start_step_) {
            start_observers();
        }
    }
    if (observing_) {
        const ObserverGains& k = gains_;
        const Vec3 a_1 = r.tail<3>().matrix();
        const Vec3 w_1 = r.head<3>().matrix();
        level_.step(a_1, k, sc_.timing.t_s);
        azimuth_.step(w_1, level_.p(), k, sc_.timing.t_s);
        const Eigen::Vector2d tilt = level_.tilt();
        // α̂_y is kept continuous (no jump at ±180°) so that smoothing and averaging work for any
        // azimuth; the result is wrapped back into (−π, π].
        const double az = azimuth_.azimuth();
        const double az_cont = n == start_step_ ? az : chi_[1] + wrap_pi(az - chi_[1]);
        chi_ << tilt[0], az_cont, tilt[1], azimuth_.eps5().x(), azimuth_.eps5().y(),
            level_.delta_ay0();
        if (n == start_step_) f_chi_.reset(chi_);
        const Chi& chi_f = f_chi_.step(chi_);  // (40)
        if (n > average_from_step_) mean_.add(chi_f);  // (42)
    }
    if (history_ != nullptr) {
        HistoryRow row;
        row.t_s = static_cast<double>(n) * sc_.timing.t_s;
        row.rate = r;
        row.chi = chi_;
        row.chi_f = f_chi_.output();
        row.mean = mean_.mean();
        row.observing = observing_;
        history_->push_back(row);
    }
}

FilterResult Aligner::result() const {
    FilterResult f;
    const Chi& m = mean_.mean();
    f.alpha_rad = Vec3(m[0], wrap_pi(m[1]), m[2]);
    f.q_0_1 = body_turn(f.alpha_rad);  // (44)
    f.eps3_radps = Vec3(m[3], m[4], 0.0);
    f.eps0_radps = to_turned(site_.q_3_0, f.eps3_radps);  // (45): frame 3 -> frame 0
    f.eps1_radps = to_turned(f.q_0_1, f.eps0_radps);      // (45): frame 0 -> frame 1
    f.delta_ay0_mps2 = m[5];
    f.coarse = coarse_;
    f.averaged_steps = mean_.count();
    return f;
}

AlignmentRun simulate_alignment(const Scenario& s, std::vector<HistoryRow>* history,
                                NoiseSource* noise) {
    AlignmentRun run;
    const Site site = s.site();
    run.truth = static_truth(site, s.alpha0_rad, s.accel, s.gyro);
    run.analytic = analytic_alignment(site, run.truth.a_1c, run.truth.omega_1c);
    run.method = method_errors(site, s.alpha0_rad, run.truth, run.analytic);
    SensorSimulator sim(s, run.truth);
    sim.set_noise(noise);
    Aligner aligner(s);
    aligner.record_history(history);
    const long ticks = s.timing.ticks_t1();
    for (long i = 0; i < ticks; ++i) aligner.tick(sim.next());
    run.filter = aligner.result();
    return run;
}

}  // namespace sinsalign
