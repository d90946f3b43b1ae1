#include "sinsalign/estimator/methods/kalman.hpp"

#include <cmath>

#include "sinsalign/estimator/information_bound.hpp"

namespace sinsalign {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

/// e^M for a small fixed-size matrix: scaling and squaring with a Taylor series of degree 16
/// (construction only).
template <int N>
Eigen::Matrix<double, N, N> expm(const Eigen::Matrix<double, N, N>& m) {
    using Mat = Eigen::Matrix<double, N, N>;
    const double norm = m.cwiseAbs().rowwise().sum().maxCoeff();
    int squarings = 0;
    double scale = 1.0;
    while (norm * scale > 0.5) {
        scale *= 0.5;
        ++squarings;
    }
    const Mat a = m * scale;
    Mat term = Mat::Identity();
    Mat sum = Mat::Identity();
    for (int k = 1; k <= 16; ++k) {
        term = term * a / static_cast<double>(k);
        sum += term;
    }
    for (int i = 0; i < squarings; ++i) sum = sum * sum;
    return sum;
}

}  // namespace

KalmanTriadModel make_kalman_triad_model(double dt_s, double noise_density, double bias_rw_psd,
                                         double amplitude, double min_frequency_hz, double damping,
                                         double quantum, double prior) {
    KalmanTriadModel m;
    const double w0 = kTwoPi * min_frequency_hz;
    const double zeta = damping;
    // σ_d: RMS of the sway in the cumulative domain at the lowest frequency, (A/ω_lo)/√2
    const double sigma_d = amplitude / w0 / std::sqrt(2.0);
    const double q_w = 4.0 * zeta * w0 * sigma_d * sigma_d;  // so that Var x2 = σ_d²
    Eigen::Matrix4d f = Eigen::Matrix4d::Zero();
    f(0, 1) = 1.0;  // p' = c + n
    f(2, 3) = 1.0;  // x1' = x2
    f(3, 2) = -w0 * w0;
    f(3, 3) = -2.0 * zeta * w0;
    Eigen::Matrix4d qc = Eigen::Matrix4d::Zero();
    qc(0, 0) = noise_density * noise_density;
    qc(1, 1) = bias_rw_psd;
    qc(3, 3) = q_w;
    // Van Loan: exp([[−F, Qc], [0, Fᵀ]] T) = [[·, Φ⁻¹Qd], [0, Φᵀ]]
    Eigen::Matrix<double, 8, 8> vl = Eigen::Matrix<double, 8, 8>::Zero();
    vl.topLeftCorner<4, 4>() = -f * dt_s;
    vl.topRightCorner<4, 4>() = qc * dt_s;
    vl.bottomRightCorner<4, 4>() = f.transpose() * dt_s;
    const Eigen::Matrix<double, 8, 8> e = expm<8>(vl);
    m.phi = e.bottomRightCorner<4, 4>().transpose();
    m.q = m.phi * e.topRightCorner<4, 4>();
    m.q = 0.5 * (m.q + m.q.transpose()).eval();
    m.r = quantum * quantum / 12.0;
    m.p0.setZero();
    m.p0(0, 0) = 4.0 * sigma_d * sigma_d + 1.0;  // p(t0) = −d(t0) + the offset of Y: wide
    m.p0(1, 1) = prior * prior;
    m.p0(2, 2) = sigma_d * sigma_d / (w0 * w0);  // the stationary disturbance
    m.p0(3, 3) = sigma_d * sigma_d;
    return m;
}

KalmanAlignment::KalmanAlignment(const Site& site, const KalmanDesign& d,
                                 const PulseWeights& pulses, double step_period_s)
    : site_(site) {
    const auto rw_psd = [](double sigma, double tau) {
        return sigma > 0.0 && tau > 0.0 ? 2.0 * sigma * sigma / tau : 0.0;
    };
    model_[0] = make_kalman_triad_model(
        step_period_s, std::max(d.gyro_arw_radprs, d.gyro_arw_floor_radprs),
        rw_psd(d.gyro_bias_instability_radps, d.gyro_bias_correlation_s), d.disturbance_gyro_radps,
        d.disturbance_min_frequency_hz, d.disturbance_damping, pulses.gyro_rad, d.prior_gyro_radps);
    model_[1] = make_kalman_triad_model(
        step_period_s, std::max(d.accel_vrw_mpsprs, d.accel_vrw_floor_mpsprs),
        rw_psd(d.accel_bias_instability_mps2, d.accel_bias_correlation_s), d.disturbance_accel_mps2,
        d.disturbance_min_frequency_hz, d.disturbance_damping, pulses.accel_mps,
        d.prior_accel_mps2);
    for (auto& x : x_) x.setZero();
    p_[0] = model_[0].p0;
    p_[1] = model_[1].p0;
}

void KalmanAlignment::start(const AnalyticSolution& coarse) noexcept {
    // The coarse mean readings: the measured vertical and the measured rate of (21)-(27) seen
    // back in the body (only a prior; its spread is the design's prior_*).
    const Vec3 a_1 = to_turned(coarse.q_0_1, Vec3(0.0, coarse.a_norm_mps2, 0.0));
    const Vec3 w_1 = to_turned(site_.q_3_0 * coarse.q_0_1, coarse.omega_9);
    for (int i = 0; i < 3; ++i) {
        x_[i] << 0.0, w_1[i], 0.0, 0.0;
        x_[3 + i] << 0.0, a_1[i], 0.0, 0.0;
    }
    p_[0] = model_[0].p0;
    p_[1] = model_[1].p0;
    y_.setZero();
    started_ = true;
    // Y(t0) = 0 by definition: the first measurement, before any step.
    update(0, y_.data());
    update(1, y_.data() + 3);
}

void KalmanAlignment::update(int triad, const double* z) noexcept {
    const KalmanTriadModel& m = model_[triad];
    Eigen::Matrix4d& p = p_[triad];
    // H = (1, 0, 0, 1): Y = p + d
    const Vec4 ph = p.col(0) + p.col(3);
    const double s = ph[0] + ph[3] + m.r;
    const Vec4 k = ph / s;
    // Joseph form: (I − K H) P (I − K H)ᵀ + K R Kᵀ
    Eigen::Matrix4d ikh = Eigen::Matrix4d::Identity();
    ikh.col(0) -= k;
    ikh.col(3) -= k;
    p = ikh * p * ikh.transpose() + (m.r * k) * k.transpose();
    for (int i = 0; i < 3; ++i) {
        Vec4& x = x_[3 * triad + i];
        const double innovation = z[i] - (x[0] + x[3]);
        x += k * innovation;
    }
}

void KalmanAlignment::step(const RateSample& s) noexcept {
    if (!started_) return;
    y_ += s.dt_s * s.rate_raw;  // the telescoping sum of (8)
    for (int triad = 0; triad < 2; ++triad) {
        const KalmanTriadModel& m = model_[triad];
        for (int i = 0; i < 3; ++i) x_[3 * triad + i] = m.phi * x_[3 * triad + i];
        p_[triad] = m.phi * p_[triad] * m.phi.transpose() + m.q;
        update(triad, y_.data() + 3 * triad);
    }
}

Array6 KalmanAlignment::mean_readings() const noexcept {
    Array6 c;
    for (int i = 0; i < 6; ++i) c[i] = x_[i][1];
    return c;
}

MethodEstimate KalmanAlignment::estimate() const noexcept {
    const Array6 c = mean_readings();
    Array6 var;
    var.head<3>().setConstant(p_[0](1, 1));
    var.tail<3>().setConstant(p_[1](1, 1));
    return estimate_from_readings(site_, c, var);
}

}  // namespace sinsalign
