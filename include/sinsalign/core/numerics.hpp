// Numerics written once for every caller (issue 22): the compensated (Neumaier) sum, the
// strapdown increment of one tick with the two-sample coning and sculling corrections. Per-tick
// code: inline, no allocation, no exception, deterministic (the same arithmetic in the same order
// for every caller, so that each keeps its bits).
#pragma once

#include <Eigen/Core>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

/// neumaier_add() on six channels at once: s[i], c[i] with x[i], the same operations channel by
/// channel (the branch taken as a select of the two sums, both computed), two channels per SSE2
/// step; the same bits as six calls of neumaier_add().
inline void neumaier_add6(double* s, double* c, const double* x) noexcept {
#if defined(__SSE2__)
    const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFF));
    for (int k = 0; k < 6; k += 2) {
        const __m128d sk = _mm_loadu_pd(s + k), xk = _mm_loadu_pd(x + k);
        const __m128d t = _mm_add_pd(sk, xk);
        const __m128d s_larger = _mm_cmpge_pd(_mm_and_pd(sk, magnitude), _mm_and_pd(xk, magnitude));
        const __m128d if_s = _mm_add_pd(_mm_sub_pd(sk, t), xk);
        const __m128d if_x = _mm_add_pd(_mm_sub_pd(xk, t), sk);
        const __m128d term = _mm_or_pd(_mm_and_pd(s_larger, if_s), _mm_andnot_pd(s_larger, if_x));
        _mm_storeu_pd(c + k, _mm_add_pd(_mm_loadu_pd(c + k), term));
        _mm_storeu_pd(s + k, t);
    }
#else
    for (int k = 0; k < 6; ++k) neumaier_add(s[k], c[k], x[k]);
#endif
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

/// The body attitude relative to its own axes frozen at t = 0 (ib0) and the body's velocity
/// increments summed in ib0, integrated tick by tick from the increments (i0, i0kf):
///   V_k = V_{k−1} + L_{k−1} Δv'_k,   L_k = normalised(L_{k−1} ∘ exp(φ_k))   (strapdown_increment).
/// One concept for every method that reads it: an Aligner with several such methods advances one
/// and hands it to each (AlignmentMethod::increment_with_ib0); a method alone advances its own,
/// the same operations in the same order, so each keeps its bits either way.
struct Ib0Track {
    Quat q_ib0_1 = Quat::Identity();  ///< the turn ib0 → body at the last tick
    Vec3 v_ib0 = Vec3::Zero();        ///< Σ L_{k−1} Δv'_k, m/s, ib0 axes
    Vec3 dtheta_prev = Vec3::Zero(), dv_prev = Vec3::Zero();

    void advance(const Vec3& dtheta, const Vec3& dv) noexcept {
        const StrapdownIncrement inc = strapdown_increment(dtheta, dv, dtheta_prev, dv_prev);
        v_ib0 += q_ib0_1 * inc.dv_mps;  // rotated with the turn at the tick's start
        q_ib0_1 = (q_ib0_1 * from_rotation_vector(inc.phi_rad)).normalized();
        dtheta_prev = dtheta;
        dv_prev = dv;
    }
};

}  // namespace sinsalign
