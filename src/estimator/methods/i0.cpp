#include "sinsalign/estimator/methods/i0.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <array>
#include <cmath>

#include "sinsalign/core/numerics.hpp"

namespace sinsalign {

Vec3 gravity_integral_i0(const Site& site, double t) noexcept {
    const Vec3 axis = site.omega_3.normalized();
    const Vec3 f0(0.0, site.g_mps2, 0.0);  // the specific force of a body at rest, frame 3
    const Vec3 f_par = f0.dot(axis) * axis;
    const Vec3 f_perp = f0 - f_par;
    const Vec3 e_x_f_perp = axis.cross(f_perp);
    const double w = site.earth.omega_radps;
    const double s = std::sin(0.5 * w * t);
    // (1 − cos Ωt)/Ω = 2 sin²(Ωt/2)/Ω, without the cancellation of 1 − cos
    return f_par * t + f_perp * (std::sin(w * t) / w) + e_x_f_perp * (2.0 * s * s / w);
}

I0Alignment::I0Alignment(const Site& site, double t1_s, int fit_every)
    : site_(site), t1_s_(t1_s), fit_every_(fit_every > 0 ? fit_every : 1) {
    axis_i0_ = site_.omega_3.normalized();
}

Vec3 I0Alignment::gravity_integral_i0(double t) const noexcept {
    return sinsalign::gravity_integral_i0(site_, t);
}

inline void I0Alignment::after_tick(const Ib0Track& track) noexcept {
    ++ticks_;
    pose_ = track.pose;
    if (ticks_ % fit_every_ == 0) fit_sample(track.velocity());
}

void I0Alignment::increment(const Array6& delta) noexcept {
    // coning (previous-tick form), sculling and rotation: ΔV in the body frame at the start of
    // the tick (numerics.hpp)
    track_.advance(delta.head<3>().matrix(), delta.tail<3>().matrix());
    after_tick(track_);
}

void I0Alignment::increment_with_ib0(const Array6&, const Ib0Track& track) noexcept {
    after_tick(track);
}

void I0Alignment::fit_sample(const Vec3& v_b) noexcept {
    const Vec3 v_i = gravity_integral_i0(time_s());
    ++n_;
    const double inv_n = 1.0 / static_cast<double>(n_);
    const Vec3 d_b = v_b - mean_b_;
    mean_b_ += d_b * inv_n;
    const Vec3 d_i = v_i - mean_i_;
    mean_i_ += d_i * inv_n;
    const Vec3 d_i_new = v_i - mean_i_;
    comoment_ += d_b * d_i_new.transpose();
    ss_i_ += d_i.dot(d_i_new);
}

Eigen::Matrix3d wahba_rotation(const Eigen::Matrix3d& b) noexcept {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d u = svd.matrixU(), v = svd.matrixV();
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (u * v.transpose()).determinant() < 0 ? -1.0 : 1.0;
    return u * d * v.transpose();
}

Quat I0Alignment::attitude() const noexcept {
    if (n_ < 3) return Quat::Identity();
    const Eigen::Matrix3d r_ib0_from_i0 = wahba_rotation(comoment_);
    // (B = Σ ΔV_b ΔV_iᵀ over the time-centered samples)
    // the rotation that maps ib0 coordinates to i0 coordinates: q_i0_ib0
    const Quat q_i0_ib0(Eigen::Matrix3d(r_ib0_from_i0.transpose()));
    const double t = time_s();
    const Quat q_i0_3t = from_rotation_vector(axis_i0_ * (site_.earth.omega_radps * t));
    const Quat q_3_1 = q_i0_3t.conjugate() * q_i0_ib0 * pose_.attitude();
    return (site_.q_3_0.conjugate() * q_3_1).normalized();
}

MethodEstimate I0Alignment::estimate() const noexcept {
    MethodEstimate m;
    m.alpha_rad = body_angles(attitude());
    m.eps3_radps.setZero();
    // least-squares scale of the fit: |a| ≈ g tr(Rᵀ B) / Σ|ΔV_i|²
    if (n_ >= 3 && ss_i_ > 0.0) {
        const double scale = (wahba_rotation(comoment_).transpose() * comoment_).trace() / ss_i_;
        m.delta_ay0_mps2 = (scale - 1.0) * site_.g_mps2;
    }
    m.has_covariance = false;
    return m;
}

AnalyticSolution I0Alignment::solution() const noexcept {
    const MethodEstimate e = estimate();
    AnalyticSolution s;
    s.beta_rad = e.alpha_rad;
    s.q_0_1 = body_turn(e.alpha_rad);
    s.delta_ay0_mps2 = e.delta_ay0_mps2;
    s.a_norm_mps2 = site_.g_mps2 + e.delta_ay0_mps2;
    s.eps3_radps.setZero();
    s.omega_9 = Vec3(site_.omega_north(), site_.omega_up(), 0.0);
    s.omega_8 = to_turned(turn_y(e.alpha_rad.y()), s.omega_9);
    return s;
}

// ---------------------------------------------------------------------------------------------
// The random part of the result (docs/methods.md, "σ of every method")

namespace {

using Mat43 = Eigen::Matrix<double, 4, 3>;
using Vec4 = Eigen::Vector4d;

Eigen::Matrix3d cross_matrix(const Vec3& a) noexcept {
    Eigen::Matrix3d m;
    m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
    return m;
}

/// One channel's share: white noise of PSD N² and a Gauss-Markov bias (σ, τ) entering the
/// outputs through h_k per sample (h_k: the outputs' response to a unit rate error over sample
/// k, times dt). White: N² dt Σ h hᵀ/dt²; Gauss-Markov (the bias constant over a sample):
/// σ² Σ_kl h_k h_lᵀ ρ^|k−l|, ρ = e^(−dt/τ), summed backwards with p_k = Σ_{l>k} ρ^(l−k) h_l.
struct ChannelSum {
    double white_var = 0.0, gm_var = 0.0, rho = 0.0;
    Vec4 p = Vec4::Zero();
    void add(const Vec4& h, Eigen::Matrix4d& cov) noexcept {
        cov += white_var * (h * h.transpose());
        if (gm_var > 0.0) {
            cov += gm_var * (h * h.transpose() + h * p.transpose() + p * h.transpose());
            p = rho * (p + h);
        }
    }
};

std::array<ChannelSum, 6> channel_sums(const ReadingNoise& noise, double dt) noexcept {
    std::array<ChannelSum, 6> c{};
    for (std::size_t j = 0; j < 6; ++j) {
        const ChannelNoise& n = noise[j];
        c[j].white_var = n.white * n.white / dt;  // per (rate error × dt)² of one sample
        if (n.gm_sigma > 0.0 && n.gm_correlation_s > 0.0) {
            c[j].gm_var = n.gm_sigma * n.gm_sigma;
            c[j].rho = std::exp(-dt / n.gm_correlation_s);
        }
    }
    return c;
}

}  // namespace

Eigen::Matrix4d i0_noise_covariance(const Site& site, const Quat& q_i0_ib0, double dt, long n,
                                    const ReadingNoise& noise) {
    Eigen::Matrix4d cov = Eigen::Matrix4d::Zero();
    if (n < 3 || !(dt > 0.0)) return cov;
    const auto u_at = [&](long k) {
        return sinsalign::gravity_integral_i0(site, static_cast<double>(k) * dt);
    };
    // the fit's normal matrix about the centered track ũ_k = V_i0(t_k) − mean (i0 axes)
    Vec3 mean = Vec3::Zero();
    for (long k = 1; k <= n; ++k) mean += u_at(k);
    mean /= static_cast<double>(n);
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    double ss = 0.0;
    for (long k = 1; k <= n; ++k) {
        const Vec3 c = u_at(k) - mean;
        m += c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose();
        ss += c.squaredNorm();
    }
    const Eigen::Matrix3d m_inv = m.inverse();
    // the body axes (ib0 ≈ body: it turns by Ω t_end) in i0, which carry each channel's noise
    const Eigen::Matrix3d axes = q_i0_ib0.toRotationMatrix();
    std::array<ChannelSum, 6> sums = channel_sums(noise, dt);
    // Backwards over the samples: the outputs o = (θ, scale × g) = Σ_n G_n δV_n; an accelerometer
    // error at sample k moves δV_n for n ≥ k (r_k = Σ_{n≥k} G_n); a gyro error moves ψ_m for
    // m ≥ k and so δV_n by −Σ_{k≤m≤n} [ΔV_m×] ψ_m (s_k = −Σ_{m≥k} r_m [ΔV_m×]) and δ by ψ_end.
    Mat43 r = Mat43::Zero(), s = Mat43::Zero();
    Mat43 end = Mat43::Zero();
    end.topRows<3>().setIdentity();
    const Eigen::Matrix4d sign = Vec4(-1.0, -1.0, -1.0, 1.0).asDiagonal();  // δ = ψ_end − θ
    Vec3 u_prev = u_at(n);
    for (long k = n; k >= 1; --k) {
        const Vec3 u = u_prev;
        u_prev = u_at(k - 1);
        const Vec3 c = u - mean;
        Mat43 g;
        g.topRows<3>() = m_inv * cross_matrix(c);
        g.row(3) = (site.g_mps2 / ss) * c.transpose();
        r += g;
        s -= r * cross_matrix(u - u_prev);
        const Mat43 h_gyro = end + sign * s, h_accel = sign * r;
        for (std::size_t j = 0; j < 3; ++j) {
            const Vec3 axis = axes.col(static_cast<Eigen::Index>(j)) * dt;
            sums[j].add(h_gyro * axis, cov);
            sums[3 + j].add(h_accel * axis, cov);
        }
    }
    // δ from i0 to frame 3 at the end: C_3(t)←i0 turns by −Ω t about the Earth's axis
    const double t_end = static_cast<double>(n) * dt;
    const Quat q_3t_i0 =
        from_rotation_vector(site.omega_3.normalized() * (site.earth.omega_radps * t_end))
            .conjugate();
    Eigen::Matrix4d to_3 = Eigen::Matrix4d::Identity();
    to_3.topLeftCorner<3, 3>() = q_3t_i0.toRotationMatrix();
    return to_3 * cov * to_3.transpose();
}

Eigen::Matrix<double, 6, 6> i0_alpha_covariance(const Site& site, const Vec3& alpha_rad,
                                                const Eigen::Matrix4d& covariance) {
    // δ_0 = C_0←3 δ = K dα, the columns of K the axes of S_α's three turns in frame 0
    const Quat y = turn_y(alpha_rad.y()), yz = y * turn_z(alpha_rad.z());
    Eigen::Matrix3d k;
    k.col(0) = yz * Vec3::UnitX();
    k.col(1) = Vec3::UnitY();
    k.col(2) = y * Vec3::UnitZ();
    Eigen::Matrix<double, 6, 4> map = Eigen::Matrix<double, 6, 4>::Zero();
    map.topLeftCorner<3, 3>() = k.inverse() * site.q_3_0.conjugate().toRotationMatrix();
    map(5, 3) = 1.0;
    return map * covariance * map.transpose();
}

Eigen::Matrix<double, 6, 6> I0Alignment::noise_covariance(const ReadingNoise& noise) const {
    if (n_ < 3) return Eigen::Matrix<double, 6, 6>::Zero();
    const Quat q_i0_ib0(Eigen::Matrix3d(wahba_rotation(comoment_).transpose()));
    const double dt = static_cast<double>(fit_every_) * t1_s_;
    return i0_alpha_covariance(site_, estimate().alpha_rad,
                               i0_noise_covariance(site_, q_i0_ib0, dt, n_, noise));
}

AnalyticSolution i0_coarse_solution(const I0Alignment& i0) noexcept { return i0.solution(); }

}  // namespace sinsalign
