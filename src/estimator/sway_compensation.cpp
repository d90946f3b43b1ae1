#include "sinsalign/estimator/sway_compensation.hpp"

#include <cmath>
#include <stdexcept>

#include "sinsalign/core/numerics.hpp"
#include "sinsalign/core/small_rotation.hpp"

namespace sinsalign {

SwayCompensator::SwayCompensator(const SwayCompensatorParams& p, double t1_s) : t1_s_(t1_s) {
    if (!(std::isfinite(t1_s) && t1_s > 0.0))
        throw std::invalid_argument("SwayCompensator: t1_s must be finite and > 0");
    if (!(p.time_constant_s > 0.0))
        throw std::invalid_argument("SwayCompensator: time_constant_s must be > 0 (or infinity)");
    if (std::isnan(p.mean_from_s))
        throw std::invalid_argument("SwayCompensator: mean_from_s is NaN");
    k_ = std::isinf(p.time_constant_s) ? 0.0 : 1.0 / p.time_constant_s;
    lag_gain_ = -std::expm1(-2.0 * k_ * t1_s);  // the rate's first-order lag at 2k, exact per tick
    const double from = std::ceil(p.mean_from_s / t1_s - 1e-9);
    mean_from_tick_ = from < 1.0 ? 1 : static_cast<long>(from);
}

const Array6& SwayCompensator::tick(const Array6& increment) noexcept {
    const Vec3 dth = increment.head<3>().matrix();
    const Vec3 dv = increment.tail<3>().matrix();
    // body turn over the tick with the two-sample coning correction, and the body increment with
    // the rotation and sculling terms (numerics.hpp)
    const StrapdownIncrement inc = strapdown_increment(dth, dv, dth_prev_, dv_prev_);
    // D's turn over the tick: its rate b held over the tick (D axes)
    const Vec3 u = t1_s_ * b_;
    // dv_D = C_D_1(t_{n-1}) (dv + ½ dθ × dv + sculling) − ½ u × (C_D_1 dv)
    const Vec3 dv_d0 = m_ * dv;
    const Vec3 dv_d = m_ * inc.dv_mps - 0.5 * u.cross(dv_d0);
    // q_D_1 <- exp(−u) ∘ q_D_1 ∘ exp(φ)
    // (the per-tick turns are small: the series of core/small_rotation.hpp, no trigonometry)
    m_ = renormalized_small(exp_small_rotation(-u) * m_ * exp_small_rotation(inc.phi_rad));
    e_ = log_small_rotation(m_);
    b_ += lag_gain_ * (k_ * e_ - b_);  // ḃ = 2k (k e − b)
    inc_.head<3>() = u.array();
    inc_.tail<3>() = dv_d.array();
    for (int i = 0; i < 6; ++i) neumaier_add(sum_[i], comp_[i], inc_[i]);
    out_ = sum_ + comp_;
    dth_prev_ = dth;
    dv_prev_ = dv;
    ++n_;
    if (n_ >= mean_from_tick_) {
        for (int i = 0; i < 3; ++i) neumaier_add(e_sum_[i], e_comp_[i], e_[i]);
        ++mean_n_;
    }
    return out_;
}

Vec3 SwayCompensator::mean_body_rotation() const noexcept {
    if (mean_n_ == 0) return Vec3::Zero();
    return (e_sum_ + e_comp_) / static_cast<double>(mean_n_);
}

Quat SwayCompensator::frame_to_mean_body() const noexcept {
    return from_rotation_vector(mean_body_rotation());
}

Quat SwayCompensator::mean_body_attitude(const Quat& q_0_D) const noexcept {
    return (q_0_D * frame_to_mean_body()).normalized();
}

Vec3 SwayCompensator::to_mean_body(const Vec3& v_D) const noexcept {
    return to_turned(frame_to_mean_body(), v_D);
}

}  // namespace sinsalign
