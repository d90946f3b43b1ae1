// Numerics written once for every caller (issue 22): the compensated (Neumaier) sum, the
// strapdown increment of one tick with the two-sample coning and sculling corrections. Per-tick
// code: inline, no allocation, no exception, deterministic (the same arithmetic in the same order
// for every caller, so that each keeps its bits).
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "sinsalign/core/quaternion.hpp"

namespace sinsalign {

/// One step of Neumaier's compensated summation: s + c is the sum so far to about one rounding
/// of the largest term, however many terms; s alone is the plain running sum.
inline void neumaier_add(double& s, double& c, double x) noexcept {
    const double t = s + x;
    if (std::abs(s) >= std::abs(x)) {
        c += (s - t) + x;
    } else {
        c += (x - t) + s;
    }
    s = t;
}

/// The strapdown increment of one tick k from the body-frame angle and velocity increments
/// Δθ_k, Δv_k and those of the previous tick (zero before the first):
///   φ_k   = Δθ_k + (Δθ_{k−1} × Δθ_k)/12                                  (coning)
///   Δv'_k = Δv_k + ½ Δθ_k × Δv_k + (Δθ_{k−1} × Δv_k + Δv_{k−1} × Δθ_k)/12  (rotation, sculling)
/// φ_k turns the body attitude over the tick (L_k = L_{k−1} ∘ exp(φ_k)); Δv'_k is the velocity
/// increment in the body axes at the start of the tick. With `coning` false φ_k = Δθ_k; with
/// `sculling` false the last term is left out (tests that show what the corrections are worth).
struct StrapdownIncrement {
    Vec3 phi_rad = Vec3::Zero();  ///< φ_k, rotation vector of the tick, body axes
    Vec3 dv_mps = Vec3::Zero();   ///< Δv'_k, body axes at the start of the tick
};

inline StrapdownIncrement strapdown_increment(const Vec3& dtheta, const Vec3& dv,
                                              const Vec3& dtheta_prev, const Vec3& dv_prev,
                                              bool coning = true, bool sculling = true) noexcept {
    StrapdownIncrement r;
    r.phi_rad = coning ? Vec3(dtheta + dtheta_prev.cross(dtheta) / 12.0) : dtheta;
    const Vec3 rotated = dv + 0.5 * dtheta.cross(dv);
    r.dv_mps =
        sculling ? Vec3(rotated + (dtheta_prev.cross(dv) + dv_prev.cross(dtheta)) / 12.0) : rotated;
    return r;
}

}  // namespace sinsalign
