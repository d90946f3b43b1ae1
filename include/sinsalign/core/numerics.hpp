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
/// increments summed in ib0, integrated from the increments (i0, i0kf):
///   V_k = V_{k−1} + L_{k−1} Δv'_k,   L_k = L_{k−1} ∘ exp(φ_k)   (strapdown_increment).
/// Two rates (issue 23): over a segment of kFlushEvery ticks from the attitude L_b and the
/// velocity V_b at its start the ticks are summed in the segment's axes, the turn L_k = L_b ∘
/// exp(σ_k) as the rotation vector σ = α + β (α = Σ Δθ, β the coning sum) and the velocity V_k =
/// V_b + L_b u_k (p, q the previous tick's Δθ, Δv):
///   β += (½ α + p/12) × Δθ,   α += Δθ,   u += Δv + (β's factor + ½ α) × Δv + (q/12) × Δθ,
/// which is φ_k and Δv'_k of strapdown_increment composed tick by tick (σ += φ + ½ σ × φ, u +=
/// Δv' + σ × Δv') to first order in the segment's turn for u, second for σ; u's second-order
/// turn ½ Σ σ × (σ × Δv') is taken as α × (α × v)/6 (v = Σ Δv), its leading term for a constant
/// rate and force. What is left out is below |σ|²|φ| and the oscillating part of |σ|²|v| per
/// segment: against the tick-by-tick composition 1e-11 rad and 1e-7 m/s over 20 s of 60″ of 2-Hz
/// coning sway and 0.5°/s (tests/test_i0.cpp). At the segment's end V_b += L_b u and L_b =
/// normalised(L_b ∘ exp(σ)). attitude() and velocity() are the values at the last
/// tick, at any tick. The sums over the ticks of each flushed segment of V_k and of L_k's
/// coefficients (last_sum; open_sums() those of the open one; L_k's to first order in σ, for a
/// mean that is normalised) give a reader its boxcar means. One concept for every method that
/// reads it: an Aligner with several such methods advances one and hands it to each
/// (AlignmentMethod::increment_with_ib0); a method alone advances its own, the same operations in
/// the same order, so each keeps its bits either way.
struct Ib0Track {
    static constexpr int kFlushEvery = 50;  ///< ticks per segment

    /// The turn at the last tick as the base and σ: cheap to copy at every tick.
    struct Pose {
        Quat q_base = Quat::Identity();  ///< L_b, ib0 → body at the segment's start
        Vec3 sigma = Vec3::Zero();       ///< σ, the turn since then, body axes at that start
        /// L at the last tick (ib0 → body).
        Quat attitude() const noexcept {
            return (q_base * from_rotation_vector(sigma)).normalized();
        }
    };
    /// Sums over ticks of V_k (ib0 axes) and of L_k's coefficients (x, y, z, w).
    struct Sums {
        Vec3 v = Vec3::Zero();
        Eigen::Vector4d q = Eigen::Vector4d::Zero();
    };

    Pose pose;
    Vec3 v_base = Vec3::Zero();  ///< V at the segment's start, m/s, ib0 axes
    // the open segment: α, β, u, v = Σ Δv and the sums over its ticks of u_k and σ_k
    Vec3 alpha = Vec3::Zero(), beta = Vec3::Zero(), u = Vec3::Zero(), v = Vec3::Zero();
    Vec3 sum_u = Vec3::Zero(), sum_sigma = Vec3::Zero();
    Vec3 dtheta_prev = Vec3::Zero(), dv_prev = Vec3::Zero();
    int open = 0;      ///< ticks in the open segment
    long flushes = 0;  ///< segments flushed so far
    Sums last_sum;     ///< the sums over the last flushed segment

    Quat attitude() const noexcept { return pose.attitude(); }
    /// u with the second-order turn of the velocity, α × (α × v)/6 (v = Σ Δv: exact for a
    /// constant rate and force, its cumulative part)
    Vec3 u_full() const noexcept { return u + alpha.cross(alpha.cross(v)) / 6.0; }
    Vec3 velocity() const noexcept { return v_base + pose.q_base * u_full(); }
    /// The sums over the ticks of the open segment (none at a flush).
    Sums open_sums() const noexcept {
        Sums s;
        if (open == 0) return s;
        s.v = static_cast<double>(open) * v_base + pose.q_base * sum_u;
        const Vec3 e = 0.5 * sum_sigma;
        s.q = (pose.q_base * Quat(static_cast<double>(open), e.x(), e.y(), e.z())).coeffs();
        return s;
    }

    void advance(const Vec3& dtheta, const Vec3& dv) noexcept {
        constexpr double kTwelfth = 1.0 / 12.0;
        const Vec3 b = 0.5 * alpha + kTwelfth * dtheta_prev;
        beta += b.cross(dtheta);
        alpha += dtheta;
        u += dv + (b + 0.5 * alpha).cross(dv) + (kTwelfth * dv_prev).cross(dtheta);
        v += dv;
        pose.sigma = alpha + beta;
        sum_u += u;
        sum_sigma += pose.sigma;
        dtheta_prev = dtheta;
        dv_prev = dv;
        if (++open == kFlushEvery) flush();
    }

  private:
    void flush() noexcept {
        last_sum = open_sums();
        v_base = velocity();
        pose.q_base = pose.attitude();
        pose.sigma.setZero();
        alpha.setZero();
        beta.setZero();
        u.setZero();
        v.setZero();
        sum_u.setZero();
        sum_sigma.setZero();
        open = 0;
        ++flushes;
    }
};

}  // namespace sinsalign
