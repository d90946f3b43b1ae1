#include "sinsalign/estimator/methods/i0.hpp"

#include <Eigen/SVD>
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

void I0Alignment::increment(const Array6& delta) noexcept {
    const Vec3 dth = delta.head<3>().matrix();
    const Vec3 dv = delta.tail<3>().matrix();
    // coning (previous-tick form), sculling and rotation: ΔV in the body frame at the start of
    // the tick (numerics.hpp)
    const StrapdownIncrement inc = strapdown_increment(dth, dv, dtheta_prev_, dv_prev_);
    v_ib0_ += q_ib0_1_ * inc.dv_mps;
    q_ib0_1_ = (q_ib0_1_ * from_rotation_vector(inc.phi_rad)).normalized();
    dtheta_prev_ = dth;
    dv_prev_ = dv;
    ++ticks_;
    if (ticks_ % fit_every_ != 0) return;
    const Vec3 v_i = gravity_integral_i0(time_s());
    ++n_;
    const double inv_n = 1.0 / static_cast<double>(n_);
    const Vec3 d_b = v_ib0_ - mean_b_;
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
    const Quat q_3_1 = q_i0_3t.conjugate() * q_i0_ib0 * q_ib0_1_;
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

AnalyticSolution i0_coarse_solution(const I0Alignment& i0) noexcept { return i0.solution(); }

}  // namespace sinsalign
