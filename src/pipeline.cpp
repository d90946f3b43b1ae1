#include "sinsalign/pipeline.hpp"

#include <cmath>

#include "sinsalign/methods/registry.hpp"

namespace sinsalign {

Aligner::Aligner(const AlignmentConfig& config, std::string_view method)
    : Aligner(config, make_method(method, config, config.site())) {}

Aligner::Aligner(const AlignmentConfig& s, std::unique_ptr<AlignmentMethod> method)
    : config_(s),
      site_(s.site()),
      time_line_(resolve_time_line(s.observer, s.timing)),
      filters_(design_seed_filters(s.filters, s.timing.t1_s, s.timing.t_s)),
      pre_(filters_, s.timing, time_line_.filter_start_s),
      method_(std::move(method)),
      f_chi_(filters_.chi) {
    averaged_ = method_->time_line() == TimeLine::smooth_and_average;
    increments_ = method_->wants_increments();
    for (int i = 0; i < 3; ++i) {
        weights_[i] = s.pulses.gyro_rad;
        weights_[3 + i] = s.pulses.accel_mps;
    }
    const double t = s.timing.t_s;
    coarse_from_step_ = step_at(time_line_.coarse_from_s, t);
    start_step_ = step_at(time_line_.start_s, t);
    average_from_step_ = step_at(s.timing.average_from_s, t);
    if (s.compensate_sway) {
        SwayCompensatorParams p;
        p.mean_from_s = s.timing.average_from_s;
        compensator_.emplace(p, s.timing.t1_s);
    }
}

Aligner::Aligner(const Aligner& o)
    : config_(o.config_),
      site_(o.site_),
      time_line_(o.time_line_),
      filters_(o.filters_),
      pre_(o.pre_),
      method_(o.method_->clone()),
      averaged_(o.averaged_),
      increments_(o.increments_),
      f_chi_(o.f_chi_),
      coarse_mean_(o.coarse_mean_),
      mean_(o.mean_),
      weights_(o.weights_),
      previous_(o.previous_),
      coarse_from_step_(o.coarse_from_step_),
      start_step_(o.start_step_),
      average_from_step_(o.average_from_step_),
      ticks_(o.ticks_),
      observing_(o.observing_),
      coarse_(o.coarse_),
      chi_(o.chi_),
      last_(o.last_),
      keep_history_(o.keep_history_),
      history_(o.history_),
      compensator_(o.compensator_),
      raw_previous_(o.raw_previous_) {}

Aligner& Aligner::operator=(const Aligner& o) {
    if (this != &o) {
        Aligner copy(o);
        *this = std::move(copy);
    }
    return *this;
}

void Aligner::keep_history() {
    keep_history_ = true;
    history_.reserve(history_.size() + static_cast<size_t>(config_.timing.ticks_t()) + 1);
}

bool Aligner::tick(const PulseCounts& counts) noexcept {
    Array6 cum;
    for (int i = 0; i < 6; ++i) cum[i] = static_cast<double>(counts[static_cast<size_t>(i)]) * weights_[i];
    return tick(cum);
}

bool Aligner::tick(const Array6& reading) noexcept {
    ++ticks_;
    const Array6* in = &reading;
    if (compensator_) {  // the readings in D from here on
        const Array6 increment = reading - raw_previous_;
        raw_previous_ = reading;
        in = &compensator_->tick(increment);
    }
    const Array6& cumulative = *in;
    if (increments_) {
        method_->increment(cumulative - previous_);
        previous_ = cumulative;
    }
    if (!pre_.tick(cumulative)) return false;
    t_step();
    return true;
}

bool Aligner::tick_prefiltered(const Array6& y_t1, int ticks) noexcept {
    ticks_ += ticks;
    if (!pre_.tick_filtered(y_t1, ticks)) return false;
    t_step();
    return true;
}

void Aligner::start_method() noexcept {
    const Array6& m = coarse_mean_.mean();
    coarse_ = analytic_alignment(site_, m.tail<3>().matrix(), m.head<3>().matrix());
    method_->start(coarse_);
    observing_ = true;
}

void Aligner::t_step() noexcept {
    const long n = pre_.steps();
    const Array6& r = pre_.rate();
    if (!observing_) {
        if (n > coarse_from_step_) coarse_mean_.add(pre_.rate_raw());
        if (n >= start_step_) start_method();
    }
    if (observing_) {
        RateSample sample;
        sample.step = n;
        sample.t_s = static_cast<double>(n) * config_.timing.t_s;
        sample.dt_s = config_.timing.t_s;
        sample.rate = r;
        sample.rate_raw = pre_.rate_raw();
        method_->step(sample);
        last_ = method_->estimate();
        // α̂_y is kept continuous (no jump at ±180°) so that smoothing and averaging work for any
        // azimuth; the result is wrapped back into (−π, π].
        const double az = last_.alpha_rad.y();
        const double az_cont = n == start_step_ ? az : chi_[1] + wrap_pi(az - chi_[1]);
        chi_ << last_.alpha_rad.x(), az_cont, last_.alpha_rad.z(), last_.eps3_radps.x(),
            last_.eps3_radps.y(), last_.delta_ay0_mps2;
        if (averaged_) {
            if (n == start_step_) f_chi_.reset(chi_);
            const Chi& chi_f = f_chi_.step(chi_);  // (40)
            if (n > average_from_step_) mean_.add(chi_f);  // (42)
        }
    }
    if (keep_history_ && history_.size() < history_.capacity()) {
        HistoryRow row;
        row.t_s = static_cast<double>(n) * config_.timing.t_s;
        row.rate = r;
        row.chi = chi_;
        row.chi_f = averaged_ ? f_chi_.output() : chi_;
        row.mean = averaged_ ? mean_.mean() : chi_;
        if (last_.has_covariance) row.sigma = last_.covariance.diagonal().array().sqrt();
        row.observing = observing_;
        history_.push_back(row);
    }
}

AlignmentEstimate Aligner::result() const {
    AlignmentEstimate f;
    f.method = std::string(method_->name());
    const Chi& m = averaged_ ? mean_.mean() : chi_;
    f.alpha_rad = Vec3(m[0], wrap_pi(m[1]), m[2]);
    f.q_0_1 = body_turn(f.alpha_rad);  // (44)
    f.eps3_radps = Vec3(m[3], m[4], 0.0);
    f.eps0_radps = to_turned(site_.q_3_0, f.eps3_radps);  // (45): frame 3 -> frame 0
    f.eps1_radps = to_turned(f.q_0_1, f.eps0_radps);      // (45): frame 0 -> frame 1
    if (compensator_) {  // D's attitude -> the body's mean attitude (docs/sway.md)
        f.q_0_1 = compensator_->mean_body_attitude(f.q_0_1);
        f.alpha_rad = body_angles(f.q_0_1);
        f.eps1_radps = to_turned(f.q_0_1, f.eps0_radps);
    }
    f.delta_ay0_mps2 = m[5];
    f.coarse = coarse_;
    f.averaged_steps = averaged_ ? mean_.count() : 0;
    f.has_covariance = last_.has_covariance;
    f.covariance = last_.covariance;
    return f;
}

long run_pipeline(Aligner& aligner, ReadingSource& source, long max_ticks) {
    Array6 cumulative;
    long n = 0;
    while ((max_ticks < 0 || n < max_ticks) && source.next(cumulative)) {
        aligner.tick(cumulative);
        ++n;
    }
    return n;
}

}  // namespace sinsalign
