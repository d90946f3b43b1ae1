#include "sinsalign/estimator/information_bound.hpp"

#include <cmath>

#include "sinsalign/estimator/analytic.hpp"

namespace sinsalign {

Estimate6 analytic_estimate_vector(const Site& site, const Array6& r) noexcept {
    const AnalyticSolution s = analytic_alignment(site, r.tail<3>().matrix(), r.head<3>().matrix());
    Estimate6 e;
    e << s.beta_rad.x(), s.beta_rad.y(), s.beta_rad.z(), s.eps3_radps.x(), s.eps3_radps.y(),
        s.delta_ay0_mps2;
    return e;
}

Matrix6 analytic_jacobian(const Site& site, const Array6& r) noexcept {
    Matrix6 j;
    for (int k = 0; k < 6; ++k) {
        const double h = k < 3 ? 1e-10 : 1e-6;
        Array6 rp = r, rm = r;
        rp[k] += h;
        rm[k] -= h;
        Estimate6 d = analytic_estimate_vector(site, rp) - analytic_estimate_vector(site, rm);
        d[1] = wrap_pi(d[1]);
        j.col(k) = d / (2.0 * h);
    }
    return j;
}

MethodEstimate estimate_from_readings(const Site& site, const Array6& readings,
                                      const Array6& reading_variance) noexcept {
    const Estimate6 e = analytic_estimate_vector(site, readings);
    MethodEstimate m;
    m.alpha_rad = e.head<3>();
    m.eps3_radps = e.segment<2>(3);
    m.delta_ay0_mps2 = e[5];
    const Matrix6 j = analytic_jacobian(site, readings);
    m.covariance = j * reading_variance.matrix().asDiagonal() * j.transpose();
    m.has_covariance = true;
    return m;
}

InformationBound information_bound(const Site& site, double arw, double vrw, double record_s) {
    InformationBound b;
    const double t = record_s;
    const double oh = site.omega_north(), ov = site.omega_up();
    const double var_l = vrw * vrw / (site.g_mps2 * site.g_mps2 * t);
    const double var_g = arw * arw / t;
    b.level_rad = std::sqrt(var_l);
    const double var_az = (var_g + ov * ov * var_l) / (oh * oh);
    b.azimuth_rad = std::sqrt(var_az);
    b.alpha_rad = Vec3(b.level_rad, b.azimuth_rad, b.level_rad);
    const double var_en = var_g + ov * ov * var_l, var_eu = var_g + oh * oh * var_l;
    b.eps3_radps = Eigen::Vector2d(std::sqrt(var_en), std::sqrt(var_eu));
    b.delta_ay0_mps2 = vrw / std::sqrt(t);
    // covariance of the closed form, in the frame-3 small rotations (level x = about north,
    // z = about east), azimuth, drifts and Δa: the tilt about north δ_N moves Ω_v into the east
    // channel (azimuth) and the tilt about east δ_E swaps north and up (ε_x3 += Ω_v δ_E,
    // ε_y3 −= Ω_h δ_E)
    Matrix6& c = b.covariance;
    c.setZero();
    c(0, 0) = var_l;
    c(2, 2) = var_l;
    c(1, 1) = var_az;
    c(3, 3) = var_en;
    c(4, 4) = var_eu;
    c(3, 4) = c(4, 3) = -ov * oh * var_l;
    c(5, 5) = vrw * vrw / t;
    return b;
}

InformationBound information_bound(const Site& site, const Vec3& alpha0_rad, double arw, double vrw,
                                   double record_s) {
    InformationBound b = information_bound(site, arw, vrw, record_s);
    const Quat q_0_1 = body_turn(alpha0_rad);
    Array6 r;
    r.head<3>() = to_turned(site.q_3_0 * q_0_1, site.omega_3).array();
    r.tail<3>() = to_turned(q_0_1, site.a_0).array();
    Array6 var;
    var.head<3>().setConstant(arw * arw / record_s);
    var.tail<3>().setConstant(vrw * vrw / record_s);
    const Matrix6 j = analytic_jacobian(site, r);
    b.covariance = j * var.matrix().asDiagonal() * j.transpose();
    for (int i = 0; i < 3; ++i) b.alpha_rad[i] = std::sqrt(b.covariance(i, i));
    b.eps3_radps = Eigen::Vector2d(std::sqrt(b.covariance(3, 3)), std::sqrt(b.covariance(4, 4)));
    b.delta_ay0_mps2 = std::sqrt(b.covariance(5, 5));
    b.azimuth_rad = b.alpha_rad.y();
    return b;
}

}  // namespace sinsalign
