// Section 3 of the seed: the analytic (noise-free) alignment (14)-(27) from mean readings. It is
// the accuracy limit the methods are judged by, and the coarse start of the pipeline. Its
// methodical errors (20), (26), (28)-(29) need the truth: methodical_errors.hpp.
#pragma once

#include "sinsalign/core/earth.hpp"

namespace sinsalign {

struct AnalyticSolution {
    Vec3 beta_rad;          ///< β = (β_x, β_y, β_z): α̂(0) by (17), (24), (18), (25)
    double a_norm_mps2;     ///< a_n = |a_1^c| (15)
    double delta_ay0_mps2;  ///< Δâ_y0^c = a_n − g (19)
    Vec3 omega_8;     ///< Ω_8^c: the measured rate in frame 8 (frame 3 turned by α_y), rad/s
    Vec3 omega_9;     ///< Ω_9^c = Y(β_y) ∘ Ω_8 ∘ Ỹ(β_y): back in frame 3, rad/s
    Vec3 eps3_radps;  ///< ε̂_3^c = (Ω_x9 − Ω cos(φ+μ), Ω_y9 − Ω sin(φ+μ), 0) (27)
    Quat q_0_1;       ///< S_β = Y(β_y) ∘ Z(β_z) ∘ X(β_x), the estimated S_α
};

/// Eqs (14)-(27) from mean body-frame readings a_1^c (m/s²) and Ω_1^c (rad/s). Exact for an
/// error-free stationary body: β = α(0) for |α_x|, |α_z| < 90° and any α_y.
AnalyticSolution analytic_alignment(const Site& site, const Vec3& a_1c, const Vec3& omega_1c);

}  // namespace sinsalign
