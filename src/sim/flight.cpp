#include "sinsalign/sim/flight.hpp"

#include <algorithm>
#include <cmath>

namespace sinsalign {

// --- truth ------------------------------------------------------------------------------------

FlightTruth::FlightTruth(const GravityModel& gravity, const Flight& flight, const Quat& q_i_1_start,
                         const Vec3& v_i_start, double t1_s, int substeps) noexcept
    : g_(gravity),
      q0_(q_i_1_start.normalized()),
      c0_(q0_.toRotationMatrix()),
      w_(flight.pitch_rate_radps),
      f_(flight.thrust_mps2),
      t1_s_(t1_s),
      h_(t1_s / std::max(1, substeps)),
      substeps_(std::max(1, substeps)) {
    x_.q_i_1 = q0_;
    x_.v_i = v_i_start;
    x_.p_i.setZero();
    x_.t_s = 0.0;
}

Quat FlightTruth::attitude_at(double t_s) const noexcept { return q0_ * turn_z(w_ * t_s); }

Vec3 FlightTruth::specific_force_i(double t_s) const noexcept {
    // Z(ωt) carries y1 to (−sin ωt, cos ωt, 0) in the body axes at the start.
    const double a = w_ * t_s;
    return c0_ * Vec3(-f_ * std::sin(a), f_ * std::cos(a), 0.0);
}

Vec3 FlightTruth::delta_v_i(double t_s) const noexcept {
    const double x = w_ * t_s;
    double c1, s1;  // (cos x − 1)/x and sin x / x
    if (std::abs(x) < 1e-4) {
        const double x2 = x * x;
        c1 = -0.5 * x + x * x2 / 24.0;
        s1 = 1.0 - x2 / 6.0 + x2 * x2 / 120.0;
    } else {
        c1 = (std::cos(x) - 1.0) / x;
        s1 = std::sin(x) / x;
    }
    return c0_ * Vec3(f_ * t_s * c1, f_ * t_s * s1, 0.0);
}

Array6 FlightTruth::true_cumulative_at(double t_s) const noexcept {
    Array6 a;
    a << 0.0, 0.0, w_ * t_s, 0.0, f_ * t_s, 0.0;
    return a;
}

void FlightTruth::step() noexcept {
    // RK4 on (p, v): ṗ = v, v̇ = f_i(t) + g(p); the time of every stage from integer counts.
    const double h = h_;
    Vec3 p = x_.p_i, v = x_.v_i;
    const double t_tick = static_cast<double>(n_) * t1_s_;
    for (int j = 0; j < substeps_; ++j) {
        const double t = t_tick + static_cast<double>(j) * h;
        const Vec3 f0 = specific_force_i(t);
        const Vec3 fm = specific_force_i(t + 0.5 * h);
        const Vec3 f1 = specific_force_i(t + h);
        const Vec3 k1p = v;
        const Vec3 k1v = f0 + g_.at(p);
        const Vec3 k2p = v + 0.5 * h * k1v;
        const Vec3 k2v = fm + g_.at(p + 0.5 * h * k1p);
        const Vec3 k3p = v + 0.5 * h * k2v;
        const Vec3 k3v = fm + g_.at(p + 0.5 * h * k2p);
        const Vec3 k4p = v + h * k3v;
        const Vec3 k4v = f1 + g_.at(p + h * k3p);
        p += (h / 6.0) * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        v += (h / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    ++n_;
    x_.p_i = p;
    x_.v_i = v;
    x_.t_s = static_cast<double>(n_) * t1_s_;
    x_.q_i_1 = attitude_at(x_.t_s);
}

SensorSimulator make_flight_sensors(const Scenario& s, const FlightTruth& truth) {
    Scenario sc = s;
    sc.gyro.disturbance.setZero();
    sc.accel.disturbance.setZero();
    StaticTruth st;  // SensorSimulator reads the true rates Ω_1S, a_1S only
    st.omega_1s = truth.body_rate_1() + s.gyro.bias;
    st.a_1s = truth.specific_force_1() + s.accel.bias;
    return SensorSimulator(sc.config(), sc.truth(), st);
}

// --- first-order error budget -----------------------------------------------------------------

ErrorBudget::ErrorBudget(const GravityModel& gravity, const FlightTruth& truth,
                         const std::array<ErrorSource, kBudgetTerms>& sources, double t1_s) noexcept
    : g_(gravity), truth_(truth), src_(sources), t1_s_(t1_s) {
    for (size_t k = 0; k < terms_.size(); ++k) terms_[k].attitude_rad = src_[k].psi0_rad;
}

namespace {
struct Kinematics {
    Mat3 c;  ///< L(t) as a matrix (body -> frame i)
    Vec3 f;  ///< specific force, frame i
};

using State9 = Eigen::Matrix<double, 9, 1>;

State9 error_rate(const State9& x, const ErrorSource& src, const Kinematics& k,
                  const Mat3& grad) noexcept {
    State9 d;
    const Vec3 psi = x.segment<3>(0);
    d.segment<3>(0) = -(k.c * src.dw_1);
    d.segment<3>(3) = -psi.cross(k.f) + k.c * src.df_1 + grad * x.segment<3>(6);
    d.segment<3>(6) = x.segment<3>(3);
    return d;
}
}  // namespace

void ErrorBudget::step(const Vec3& p_truth_i) noexcept {
    const double h = t1_s_;
    const double t = static_cast<double>(n_) * h;
    const Kinematics k0{truth_.attitude_at(t).toRotationMatrix(), truth_.specific_force_i(t)};
    const Kinematics km{truth_.attitude_at(t + 0.5 * h).toRotationMatrix(),
                        truth_.specific_force_i(t + 0.5 * h)};
    const Kinematics k1{truth_.attitude_at(t + h).toRotationMatrix(),
                        truth_.specific_force_i(t + h)};
    const Mat3 grad = g_.gradient(p_truth_i);
    for (size_t j = 0; j < terms_.size(); ++j) {
        ErrorTerm& e = terms_[j];
        State9 x;
        x << e.attitude_rad, e.velocity_mps, e.position_m;
        const State9 a = error_rate(x, src_[j], k0, grad);
        const State9 b = error_rate(x + 0.5 * h * a, src_[j], km, grad);
        const State9 c = error_rate(x + 0.5 * h * b, src_[j], km, grad);
        const State9 d = error_rate(x + h * c, src_[j], k1, grad);
        x += (h / 6.0) * (a + 2.0 * b + 2.0 * c + d);
        e.attitude_rad = x.segment<3>(0);
        e.velocity_mps = x.segment<3>(3);
        e.position_m = x.segment<3>(6);
    }
    ++n_;
}

ErrorTerm ErrorBudget::total() const noexcept {
    ErrorTerm s;
    for (const ErrorTerm& e : terms_) {
        s.attitude_rad += e.attitude_rad;
        s.velocity_mps += e.velocity_mps;
        s.position_m += e.position_m;
    }
    return s;
}

// --- the whole flight -------------------------------------------------------------------------

namespace {
ErrorTerm difference(const NavState& nav, const NavState& truth) {
    ErrorTerm e;
    e.attitude_rad = attitude_error(truth.q_i_1, nav.q_i_1);
    e.velocity_mps = nav.v_i - truth.v_i;
    e.position_m = nav.p_i - truth.p_i;
    return e;
}
}  // namespace

namespace {
/// The sources of the budget (reading = (true + bias)/(1 + δK); compensated gyro: − ε̂_1).
void set_budget_sources(FlightResult& r, const Scenario& s, const AlignmentRun& run,
                        const FlightTruth& truth) {
    const Vec3 kw = Vec3::Ones() + s.accel.scale_error;
    const Vec3 kg = Vec3::Ones() + s.gyro.scale_error;
    r.initial_attitude_error_rad = attitude_error(run.truth.q_0_1, run.filter.q_0_1);
    r.sources[kAttitudeTerm].psi0_rad = r.initial_attitude_error_rad;
    r.sources[kAccelBiasTerm].df_1 = s.accel.bias.cwiseQuotient(kw);
    r.sources[kAccelScaleTerm].df_1 =
        -s.accel.scale_error.cwiseQuotient(kw).cwiseProduct(truth.specific_force_1());
    r.sources[kGyroDriftTerm].dw_1 = s.gyro.bias.cwiseQuotient(kg) - run.filter.eps1_radps;
    r.sources[kGyroScaleTerm].dw_1 =
        -s.gyro.scale_error.cwiseQuotient(kg).cwiseProduct(truth.body_rate_1());
}

/// The second-order remainder of the attitude term, M = R(−φ) − I + [φ×]: M·ΔV(t), M·∫ΔV dt;
/// and the attitude error's cross terms with the sensor terms.
struct AttitudeRemainder {
    Vec3 phi;
    Mat3 second;

    explicit AttitudeRemainder(const Vec3& p) : phi(p) {
        Mat3 phi_cross;
        phi_cross << 0.0, -phi.z(), phi.y(), phi.z(), 0.0, -phi.x(), -phi.y(), phi.x(), 0.0;
        second = from_rotation_vector(-phi).toRotationMatrix() - Mat3::Identity() + phi_cross;
    }
    ErrorTerm sensor_cross(const ErrorBudget& budget) const {
        ErrorTerm c;
        for (int k = kAccelBiasTerm; k < kBudgetTerms; ++k) {
            c.velocity_mps -= phi.cross(budget.term(k).velocity_mps);
            c.position_m -= phi.cross(budget.term(k).position_m);
        }
        return c;
    }
    /// The budget's prediction with ΔV(t) = delta_v and ∫ΔV dt = dv_integral.
    ErrorTerm predicted(const ErrorBudget& budget, const Vec3& delta_v,
                        const Vec3& dv_integral) const {
        ErrorTerm e = budget.total();
        const ErrorTerm c = sensor_cross(budget);
        e.velocity_mps += second * delta_v + c.velocity_mps;
        e.position_m += second * dv_integral + c.position_m;
        return e;
    }
};

/// A row of the history: the truth, both strapdowns' errors and the budget's prediction.
FlightSample flight_sample(const FlightTruth& truth, const Strapdown& ideal,
                           const Strapdown& aligned, const ErrorBudget& budget,
                           const AttitudeRemainder& rem, const Vec3& dv_integral) {
    FlightSample row;
    row.t_s = truth.state().t_s;
    row.truth = truth.state();
    row.ideal = difference(ideal.state(), truth.state());
    row.aligned = difference(aligned.state(), truth.state());
    row.predicted = rem.predicted(budget, truth.delta_v_i(row.t_s), dv_integral);
    return row;
}

/// The flight's end: the states, their errors, the budget and its remainders.
void finish_flight(FlightResult& r, const FlightTruth& truth, const Strapdown& ideal,
                   const Strapdown& aligned, const ErrorBudget& budget,
                   const AttitudeRemainder& rem, const Vec3& dv_integral) {
    r.delta_v_i = truth.delta_v_i(truth.state().t_s);
    r.truth_end = truth.state();
    r.ideal_end = ideal.state();
    r.aligned_end = aligned.state();
    r.ideal = difference(ideal.state(), truth.state());
    r.aligned = difference(aligned.state(), truth.state());
    for (size_t j = 0; j < r.budget.size(); ++j) r.budget[j] = budget.term(static_cast<int>(j));
    r.attitude_second_order.velocity_mps = rem.second * r.delta_v_i;
    r.attitude_second_order.position_m = rem.second * dv_integral;
    r.attitude_sensor_cross = rem.sensor_cross(budget);
    r.predicted = rem.predicted(budget, truth.delta_v_i(truth.state().t_s), dv_integral);
}
}  // namespace

FlightResult simulate_flight(const Scenario& s, const AlignmentRun& run,
                             std::vector<FlightSample>* history, double history_period_s,
                             const Rng* noise_stream) {
    FlightResult r;
    r.flight = s.flight;
    const Site site = s.site();
    const GravityModel gravity(site);
    const double t1 = s.timing.sample_period_s;
    r.ticks = std::lround(s.flight.duration_s / t1);

    // Frame i = frame 0 at the end of the alignment: the launcher's inertial velocity is V_0^H.
    NavState start;
    start.q_i_1 = run.truth.q_0_1;
    start.v_i = site.velocity_0;
    FlightTruth truth(gravity, s.flight, start.q_i_1, start.v_i, t1);
    Strapdown ideal(gravity, start, t1);
    NavState aligned_start = start;
    aligned_start.q_i_1 = run.filter.q_0_1;  // M_α
    Strapdown aligned(gravity, aligned_start, t1);
    SensorSimulator sensors = make_flight_sensors(s, truth);
    if (noise_stream != nullptr) sensors.add_random_errors(s.random, *noise_stream);
    ReadingCompensator compensate(sensors.nominal_weights(), run.filter.eps1_radps, t1);
    set_budget_sources(r, s, run, truth);
    ErrorBudget budget(gravity, truth, r.sources, t1);
    r.velocity_quantum_mps = s.pulses.accel_mps;
    r.truth_start = truth.state();
    const AttitudeRemainder rem(r.initial_attitude_error_rad);
    Vec3 dv_prev = Vec3::Zero(), dv_integral = Vec3::Zero();

    const long every = std::max<long>(1, std::lround(history_period_s / t1));
    const auto record = [&]() {
        if (history != nullptr)
            history->push_back(flight_sample(truth, ideal, aligned, budget, rem, dv_integral));
    };
    if (history != nullptr)
        history->reserve(history->size() + static_cast<size_t>(r.ticks / every) + 2);
    record();

    Array6 exact_prev = Array6::Zero();
    for (long k = 1; k <= r.ticks; ++k) {
        const Array6 exact = truth.true_cumulative_at(static_cast<double>(k) * t1);
        const Array6 d = exact - exact_prev;
        exact_prev = exact;
        ideal.step(d.head<3>().matrix(), d.tail<3>().matrix());
        Vec3 dtheta, dv;
        compensate.increments(sensors.next(), dtheta, dv);
        aligned.step(dtheta, dv);
        budget.step(truth.state().p_i);
        truth.step();
        const Vec3 dv_now = truth.delta_v_i(truth.state().t_s);
        dv_integral += (0.5 * t1) * (dv_prev + dv_now);
        dv_prev = dv_now;
        if (k % every == 0 || k == r.ticks) record();
    }
    finish_flight(r, truth, ideal, aligned, budget, rem, dv_integral);
    return r;
}

}  // namespace sinsalign
