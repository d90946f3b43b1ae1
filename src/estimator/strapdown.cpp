#include "sinsalign/estimator/strapdown.hpp"

#include <cmath>

#include "sinsalign/core/numerics.hpp"

namespace sinsalign {

// --- gravity ----------------------------------------------------------------------------------

GravityModel::GravityModel(const Site& site) {
    r0_i_ = to_turned(site.q_7_0, Vec3(0.0, site.radius_m, 0.0));
    const double r = r0_i_.norm();
    const Vec3 u = r0_i_ / r;
    const Vec3& g0 = site.gravitation_0;
    const double w_norm = site.omega_0.norm();
    // g0 = a·u + κ·ŵ (both lie in the launch meridian plane): a 2×2 normal system.
    double a = g0.dot(u);
    double kappa = 0.0;
    Vec3 w = Vec3::Zero();
    if (w_norm > 0.0) {
        w = site.omega_0 / w_norm;
        const double c = u.dot(w);
        const double det = 1.0 - c * c;
        if (det > 1e-12) {
            const double gu = g0.dot(u), gw = g0.dot(w);
            a = (gu - c * gw) / det;
            kappa = (gw - c * gu) / det;
        }
    }
    mu_ = -a * r * r;
    axial_ = kappa * w;
}

Mat3 GravityModel::gradient(const Vec3& p_i) const noexcept {
    const Vec3 r = r0_i_ + p_i;
    const double n2 = r.squaredNorm();
    if (n2 == 0.0 || mu_ == 0.0) return Mat3::Zero();
    const double n = std::sqrt(n2);
    const double k = mu_ / (n2 * n);
    return k * (3.0 * r * r.transpose() / n2 - Mat3::Identity());
}

// --- strapdown integrator ---------------------------------------------------------------------

Strapdown::Strapdown(const GravityModel& gravity, const NavState& initial, double t1_s,
                     StrapdownOptions options) noexcept
    : g_(gravity), x_(initial), t1_s_(t1_s), opt_(options) {
    x_.q_i_1.normalize();
}

void Strapdown::step(const Vec3& dtheta, const Vec3& dv) noexcept {
    const double T = t1_s_;
    // Attitude: rotation vector of the tick with the two-sample (previous + current) coning term;
    // velocity: the body increment carried to the body frame at the start of the tick, with the
    // rotation compensation ½ Δθ × Δv and the two-sample sculling term (numerics.hpp).
    const StrapdownIncrement inc =
        strapdown_increment(dtheta, dv, dtheta_prev_, dv_prev_, opt_.coning, opt_.sculling);
    const Vec3& phi = inc.phi_rad;
    const Vec3 dv_i = x_.q_i_1 * inc.dv_mps;  // to_base(L_{k-1}, ·)
    const Vec3 g_mid = g_.at(x_.p_i + (0.5 * T) * x_.v_i);
    const Vec3 v_new = x_.v_i + dv_i + T * g_mid;
    x_.p_i += (0.5 * T) * (x_.v_i + v_new);
    x_.v_i = v_new;
    x_.q_i_1 = x_.q_i_1 * from_rotation_vector(phi);
    x_.q_i_1.normalize();
    ++n_;
    x_.t_s = static_cast<double>(n_) * T;
    dtheta_prev_ = dtheta;
    dv_prev_ = dv;
}

// --- compensation of the readings -------------------------------------------------------------

ReadingCompensator::ReadingCompensator(const Array6& nominal_weights, const Vec3& eps1_radps,
                                       double t1_s) noexcept
    : weights_(nominal_weights), drift_step_(eps1_radps * t1_s) {}

void ReadingCompensator::increments(const PulseCounts& counts, Vec3& dtheta_1,
                                    Vec3& dv_1) noexcept {
    for (int i = 0; i < 3; ++i) {
        const auto gi = static_cast<size_t>(i), ai = static_cast<size_t>(3 + i);
        dtheta_1[i] = static_cast<double>(counts[gi] - prev_[gi]) * weights_[i] - drift_step_[i];
        dv_1[i] = static_cast<double>(counts[ai] - prev_[ai]) * weights_[3 + i];
    }
    prev_ = counts;
}

}  // namespace sinsalign
