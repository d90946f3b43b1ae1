#include "sinsalign/estimator/pipeline.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "sinsalign/core/units.hpp"
#include "sinsalign/estimator/information_bound.hpp"
#include "sinsalign/estimator/methods/i0.hpp"
#include "sinsalign/estimator/methods/registry.hpp"

namespace sinsalign {

namespace {
std::unique_ptr<AlignmentMethod> checked(std::unique_ptr<AlignmentMethod> m) {
    if (!m) throw std::invalid_argument("Aligner: no method");
    return m;
}
}  // namespace

Aligner::Aligner(const AlignmentConfig& config, std::string_view method)
    : Aligner(config, make_method(method, config, config.site())) {}

Aligner::Aligner(const AlignmentConfig& config, const std::vector<std::string>& methods)
    : Aligner(config, make_method(methods.empty() ? std::string_view() : methods.front(), config,
                                  config.site())) {
    for (std::size_t i = 1; i < methods.size(); ++i)
        add_track(make_method(methods[i], config, site_));
}

Aligner::Aligner(const AlignmentConfig& s, std::unique_ptr<AlignmentMethod> method)
    : config_(s),
      site_(s.site()),
      time_line_(resolve_time_line(s.observer, s.timing)),
      filters_(design_seed_filters(s.filters, s.timing.sample_period_s, s.timing.step_period_s)),
      pre_(filters_, s.timing, time_line_.filter_start_s) {
    tracks_.reserve(8);
    add_track(checked(std::move(method)));
    for (int i = 0; i < 3; ++i) {
        weights_[i] = s.pulses.gyro_rad;
        weights_[3 + i] = s.pulses.accel_mps;
    }
    const double t = s.timing.step_period_s;
    coarse_from_step_ = step_at(time_line_.coarse_from_s, t);
    start_step_ = step_at(time_line_.start_s, t);
    average_from_step_ = step_at(s.timing.average_from_s, t);
    if (s.compensate_sway) {
        SwayCompensatorParams p;
        p.mean_from_s = s.timing.average_from_s;
        compensator_.emplace(p, s.timing.sample_period_s);
    }
}

void Aligner::add_track(std::unique_ptr<AlignmentMethod> method) {
    if (tracks_.size() == tracks_.capacity())
        throw std::invalid_argument("Aligner: at most 8 methods side by side");
    Track k;
    k.averaged = method->time_line() == TimeLine::smooth_and_average;
    k.increments = method->wants_increments();
    increments_ = increments_ || k.increments;
    k.method = std::move(method);
    k.f_chi = IirFilter<6>(filters_.chi);
    tracks_.push_back(std::move(k));
    int readers = 0;
    for (const Track& t : tracks_) readers += t.increments && t.method->wants_ib0_track() ? 1 : 0;
    shared_ib0_ = readers >= 2;
    for (Track& t : tracks_) t.ib0 = shared_ib0_ && t.increments && t.method->wants_ib0_track();
}

Aligner::Aligner(const Aligner& o)
    : config_(o.config_),
      site_(o.site_),
      time_line_(o.time_line_),
      filters_(o.filters_),
      pre_(o.pre_),
      increments_(o.increments_),
      shared_ib0_(o.shared_ib0_),
      ib0_(o.ib0_),
      coarse_mean_(o.coarse_mean_),
      weights_(o.weights_),
      previous_(o.previous_),
      coarse_from_step_(o.coarse_from_step_),
      start_step_(o.start_step_),
      average_from_step_(o.average_from_step_),
      ticks_(o.ticks_),
      observing_(o.observing_),
      coarse_(o.coarse_),
      keep_history_(o.keep_history_),
      noise_(o.noise_),
      noise_reading_(o.noise_reading_),
      noise_previous_(o.noise_previous_),
      coarse_readings_(o.coarse_readings_),
      line_{o.line_[0], o.line_[1]},
      phi_(o.phi_),
      compensator_(o.compensator_),
      raw_previous_(o.raw_previous_) {
    tracks_.reserve(o.tracks_.capacity());
    for (const Track& t : o.tracks_) {  // every member of Track, the method cloned
        tracks_.push_back({t.method->clone(), t.averaged, t.increments, t.ib0, t.f_chi, t.mean,
                           t.chi, t.last, t.stale, t.history});
        if (keep_history_) tracks_.back().history.reserve(t.history.capacity());
    }
}

Aligner& Aligner::operator=(const Aligner& o) {
    if (this != &o) {
        Aligner copy(o);
        *this = std::move(copy);
    }
    return *this;
}

void Aligner::keep_history() {
    keep_history_ = true;
    for (Track& k : tracks_)
        k.history.reserve(k.history.size() + static_cast<size_t>(config_.timing.ticks_t()) + 1);
}

bool Aligner::tick(const PulseCounts& counts) noexcept {
    Array6 cum;
    for (int i = 0; i < 6; ++i)
        cum[i] = static_cast<double>(counts[static_cast<size_t>(i)]) * weights_[i];
    return tick(cum);
}

bool Aligner::tick(const Array6& reading) noexcept {
    ++ticks_;
    if (compensator_ || increments_) return tick_with_extras(reading);
    if (!pre_.tick(reading)) return false;
    phi_ = reading.head<3>().matrix();  // at T steps only: the raw cumulative gyro angles
    if (noise_) noise_reading_ = reading;
    t_step();
    return true;
}

bool Aligner::tick_with_extras(const Array6& reading) noexcept {
    const Array6* in = &reading;
    if (compensator_) {  // the readings in D from here on
        const Array6 increment = reading - raw_previous_;
        raw_previous_ = reading;
        in = &compensator_->tick(increment);
    }
    const Array6& cumulative = *in;
    if (increments_) {
        const Array6 delta = cumulative - previous_;
        previous_ = cumulative;
        if (shared_ib0_) ib0_.advance(delta.head<3>().matrix(), delta.tail<3>().matrix());
        for (Track& k : tracks_) {
            if (k.ib0)
                k.method->increment_with_ib0(delta, ib0_);
            else if (k.increments)
                k.method->increment(delta);
        }
    }
    if (!pre_.tick(cumulative)) return false;
    phi_ = reading.head<3>().matrix();  // the raw readings, before any compensation
    if (noise_) noise_reading_ = reading;
    t_step();
    return true;
}

bool Aligner::tick_prefiltered(const Array6& y_t1, int ticks) noexcept {
    ticks_ += ticks;
    if (!pre_.tick_filtered(y_t1, ticks)) return false;
    phi_ = y_t1.head<3>().matrix();  // only the T1-filtered angles reach this path
    t_step();
    return true;
}

void Aligner::t_step() noexcept {
    const long n = pre_.steps();
    const Array6& r = pre_.rate();
    const long from[2] = {start_step_, average_from_step_};
    for (int w = 0; w < 2; ++w) {
        if (n < from[w]) continue;
        LineSums& l = line_[w];
        const double t = static_cast<double>(n - from[w]) * config_.timing.step_period_s;
        l.n += 1.0;
        l.t += t;
        l.tt += t * t;
        l.phi += phi_;
        l.t_phi += t * phi_;
    }
    if (!observing_) {
        if (n > coarse_from_step_) coarse_mean_.add(pre_.rate_raw());
        if (n >= start_step_) {
            const Array6& m = coarse_mean_.mean();
            coarse_readings_ = m;
            coarse_ = analytic_alignment(site_, m.tail<3>().matrix(), m.head<3>().matrix());
            for (Track& k : tracks_) k.method->start(coarse_);
            observing_ = true;
        }
    }
    if (noise_) {  // the raw readings' increments over T (no filter shapes their noise)
        for (int j = 0; j < 6; ++j)
            (*noise_)[static_cast<std::size_t>(j)].add(noise_reading_[j] - noise_previous_[j]);
        noise_previous_ = noise_reading_;
    }
    if (observing_) {
        RateSample sample;
        sample.step = n;
        sample.t_s = static_cast<double>(n) * config_.timing.step_period_s;
        sample.dt_s = config_.timing.step_period_s;
        sample.rate = r;
        sample.rate_raw = pre_.rate_raw();
        for (Track& k : tracks_) step_track(k, sample);
    }
    if (keep_history_)
        for (Track& k : tracks_) record(k, r);
}

void Aligner::step_track(Track& k, const RateSample& sample) noexcept {
    const long n = sample.step;
    k.method->step(sample);
    // χ is needed at every step only to be smoothed and averaged (40)-(42), or for the history;
    // otherwise the estimate is asked once, by result()
    if (!k.averaged && !keep_history_) {
        k.stale = true;
        return;
    }
    refresh_chi(k, n);
    if (k.averaged) {
        if (n == start_step_) k.f_chi.reset(k.chi);
        const Chi& chi_f = k.f_chi.step(k.chi);         // (40)
        if (n > average_from_step_) k.mean.add(chi_f);  // (42)
    }
}

void Aligner::refresh_chi(Track& k, long n) noexcept {
    k.last = k.method->estimate();
    k.stale = false;
    // α̂_y is kept continuous (no jump at ±180°) so that smoothing and averaging work for any
    // azimuth; the result is wrapped back into (−π, π].
    const double az = k.last.alpha_rad.y();
    const double az_cont = n == start_step_ ? az : k.chi[1] + wrap_pi(az - k.chi[1]);
    k.chi << k.last.alpha_rad.x(), az_cont, k.last.alpha_rad.z(), k.last.eps3_radps.x(),
        k.last.eps3_radps.y(), k.last.delta_ay0_mps2;
}

void Aligner::record(Track& k, const Array6& rate) noexcept {
    if (k.history.size() >= k.history.capacity()) return;  // never reallocates per tick
    HistoryRow row;
    row.t_s = static_cast<double>(pre_.steps()) * config_.timing.step_period_s;
    row.rate = rate;
    row.chi = k.chi;
    row.chi_f = k.averaged ? k.f_chi.output() : k.chi;
    row.mean = k.averaged ? k.mean.mean() : k.chi;
    if (k.last.has_covariance) row.sigma = k.last.covariance.diagonal().array().sqrt();
    row.observing = observing_;
    k.history.push_back(row);
}

Vec3 Aligner::turn_from_mean(int window) const noexcept {
    const LineSums& l = line_[window];
    const long from = window == 0 ? start_step_ : average_from_step_;
    const double det = l.n * l.tt - l.t * l.t;
    if (l.n < 3.0 || !(det > 0.0)) return Vec3::Zero();
    const Vec3 slope = (l.n * l.t_phi - l.t * l.phi) / det;
    const Vec3 offset = (l.phi - slope * l.t) / l.n;
    const double t_end = static_cast<double>(pre_.steps() - from) * config_.timing.step_period_s;
    return phi_ - (offset + slope * t_end);
}

AlignmentEstimate Aligner::result(std::size_t i) const {
    const Track& k = tracks_.at(i);
    AlignmentEstimate f;
    f.method = std::string(k.method->name());
    // a last-estimate method: its estimate now (asked here when the steps did not ask it)
    const MethodEstimate last = k.stale ? k.method->estimate() : k.last;
    Chi m;
    if (k.averaged) {
        m = k.mean.mean();
    } else {
        m << last.alpha_rad.x(), last.alpha_rad.y(), last.alpha_rad.z(), last.eps3_radps.x(),
            last.eps3_radps.y(), last.delta_ay0_mps2;
    }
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
    f.averaged_steps = k.averaged ? k.mean.count() : 0;
    f.has_covariance = last.has_covariance;
    f.covariance = last.covariance;
    HandOver& h = f.hand_over;
    h.t_s = static_cast<double>(ticks_) * config_.timing.sample_period_s;
    h.estimate_instant = k.method->attitude_instant();
    h.q_0_1 = f.q_0_1;
    if (h.estimate_instant == AttitudeInstant::record_mean && !compensator_) {
        h.q_0_1 = (f.q_0_1 * from_rotation_vector(turn_from_mean(k.averaged ? 1 : 0))).normalized();
        h.propagated = true;
    }
    if (noise_) add_noise_covariance(f, k);
    return f;
}

void Aligner::measure_noise() {
    const double t = config_.timing.step_period_s;
    noise_.emplace(std::array<AllanAccumulator, 6>{AllanAccumulator(t), AllanAccumulator(t),
                                                   AllanAccumulator(t), AllanAccumulator(t),
                                                   AllanAccumulator(t), AllanAccumulator(t)});
}

void Aligner::check_design_noise(AlignmentEstimate& f) const {
    // Only a record whose gyros fit the noise model says what the noise is (docs/methods.md).
    for (std::size_t j = 0; j < 3; ++j)
        if (!f.noise_fit[j].fitted || !f.noise_fit[j].fits_model) return;
    const KalmanDesign& k = config_.kalman;  // kalman and i0kf both take these densities
    const double design_g = std::max(k.gyro_arw_radprs, k.gyro_arw_floor_radprs);
    const double design_a = std::max(k.accel_vrw_mpsprs, k.accel_vrw_floor_mpsprs);
    double measured_g = 0.0, measured_a = 0.0;
    for (std::size_t j = 0; j < 3; ++j) {
        measured_g = std::max(measured_g, f.noise[j].white);
        if (f.noise_fit[3 + j].fitted && f.noise_fit[3 + j].fits_model)
            measured_a = std::max(measured_a, f.noise[3 + j].white);
    }
    constexpr double kFactor = 2.0;  // beyond the spread of a fitted density (a few per cent)
    if (!(measured_g > kFactor * design_g) && !(measured_a > kFactor * design_a)) return;
    // The method's covariance assumes less noise than the record holds: raise each variance to
    // at least the information bound of the measured white noise over the record (no unbiased
    // estimator does better), adding a diagonal so the matrix stays a covariance.
    const double record_s =
        static_cast<double>((*noise_)[0].ticks()) * config_.timing.step_period_s;
    Array6 var;
    for (int j = 0; j < 6; ++j) {
        const double n = f.noise[static_cast<std::size_t>(j)].white;
        var[j] = n * n / record_s;
    }
    const MethodEstimate bound = estimate_from_readings(site_, coarse_readings_, var);
    for (int i = 0; i < 6; ++i)
        f.covariance(i, i) += std::max(0.0, bound.covariance(i, i) - f.covariance(i, i));
    char text[400];
    std::snprintf(text, sizeof text,
                  "the method's design assumes white noise of %.3g deg/sqrt(h) (gyro) and %.3g "
                  "m/s/sqrt(h) (accelerometer), the record's measured noise is %.3g deg/sqrt(h) "
                  "and %.3g m/s/sqrt(h): its covariance is optimistic, so sigma is raised to the "
                  "information bound of the measured noise; set [kalman] from the record "
                  "(sinsalign init --noise-from LOG)",
                  design_g * 60.0 / units::kRadPerDeg, design_a * 60.0,
                  measured_g * 60.0 / units::kRadPerDeg, measured_a * 60.0);
    f.noise_sigma_note = text;
}

namespace {

/// Whether the measured noise of every channel is one to build σ on (docs/methods.md, "σ of every
/// method"). The gyros carry the heading: their noise must fit the model (a record in motion
/// does not); false, and the note why, otherwise. An accelerometer whose white noise hides under
/// the pulse rounding within the record (no fit, or a poor one) is taken as fitted, and said so
/// in the note: its share, the tilt, is small beside the rounding's own.
bool noise_fits_for_sigma(AlignmentEstimate& f) {
    static constexpr const char* kChannel[6] = {
        "gyro x", "gyro y", "gyro z", "accelerometer x", "accelerometer y", "accelerometer z"};
    for (std::size_t j = 0; j < 6; ++j) {
        const NoiseFit& fit = f.noise_fit[j];
        char chi2[32];
        std::snprintf(chi2, sizeof chi2, "%.3g", fit.chi2_per_dof);
        if (j < 3 && !fit.fitted) {
            f.noise_sigma_note = std::string(
                                     "no sigma: the record is too short to fit the noise "
                                     "of ") +
                                 kChannel[j] + " (fewer than 6 Allan points)";
            return false;
        }
        if (j < 3 && !fit.fits_model) {
            f.noise_sigma_note = std::string("no sigma: the readings of ") + kChannel[j] +
                                 " do not fit a white + Gauss-Markov noise model (chi2/dof " +
                                 chi2 +
                                 " > 3): a disturbance or motion dominates their Allan deviation";
            return false;
        }
        if (j >= 3 && fit.fitted && fit.fits_model && !(fit.white > 0.0))
            f.noise_sigma_note += std::string(f.noise_sigma_note.empty() ? "" : "; ") +
                                  kChannel[j] +
                                  ": no white noise seen above the pulse rounding in this "
                                  "record, taken as 0 (pitch and roll sigma are lower bounds)";
        if (j >= 3 && (!fit.fitted || !fit.fits_model))
            f.noise_sigma_note += std::string(f.noise_sigma_note.empty() ? "" : "; ") +
                                  kChannel[j] +
                                  (fit.fitted ? std::string(": poor noise fit (chi2/dof ") + chi2 +
                                                    "), its share approximate"
                                              : std::string(": noise below the pulse rounding "
                                                            "in this record, taken as 0 (pitch "
                                                            "and roll sigma are lower bounds)"));
    }
    return true;
}

}  // namespace

const std::array<NoiseFit, 6>& Aligner::measured_noise_fits() const {
    const std::int64_t samples = (*noise_)[0].ticks();
    if (!noise_fits_ || noise_fits_ticks_ != samples) {
        std::array<NoiseFit, 6> fits;
        for (std::size_t j = 0; j < 6; ++j) {
            NoiseFitOptions options;  // the fit starts where the pulse rounding no longer rules
            options.quantum = j < 3 ? config_.pulses.gyro_rad : config_.pulses.accel_mps;
            fits[j] = fit_noise((*noise_)[j].curve(), options);
        }
        noise_fits_ = fits;
        noise_fits_ticks_ = samples;
    }
    return *noise_fits_;
}

void Aligner::add_noise_covariance(AlignmentEstimate& f, const Track& k) const {
    f.noise_fit = measured_noise_fits();
    for (std::size_t j = 0; j < 6; ++j) {
        const NoiseFit& fit = f.noise_fit[j];
        f.noise[j] = {fit.white, fit.gm_sigma, fit.gm_correlation_s};
    }
    f.noise_measured = true;
    if (f.has_covariance) {  // the method's own covariance is its σ, unless the data deny it
        check_design_noise(f);
        return;
    }
    // the one last-estimate method without a covariance that has a noise model of its own
    const auto* i0 = dynamic_cast<const I0Alignment*>(k.method.get());
    if (!k.averaged && i0 == nullptr) {
        f.noise_sigma_note =
            "no sigma for this method: it has no covariance, and its spread is not the chain "
            "model's (the observers') nor the information bound's";
        return;
    }
    if (!noise_fits_for_sigma(f)) return;
    if (i0 != nullptr) {
        f.noise_covariance = i0->noise_covariance(f.noise);
    } else {
        const Eigen::Matrix<double, 6, 6> jac = analytic_jacobian(site_, coarse_readings_);
        f.noise_covariance = observer_noise_covariance(NoiseChainModel(config_), jac, f.noise);
    }
    f.has_noise_covariance = true;
}

}  // namespace sinsalign
