#include "sinsalign/sim/methodical_errors.hpp"

#include <cmath>

namespace sinsalign {

MethodErrors method_errors(const Site& site, const Vec3& alpha0_rad, const StaticTruth& truth,
                           const AnalyticSolution& sol) {
    MethodErrors m;
    // (14): the accelerometer error expressed in frame 0 turned by α_y (frame 2 of the observers).
    const Vec3 da_2 = to_turned(turn_y(alpha0_rad.y()), truth.delta_a0_sigma);
    const Vec3& a = truth.a_1c;
    // (20). The denominator of δα_x is |a| cos α_z, as printed. For δα_z the printed denominator
    // sqrt((a_x1 cos β_x)² + a_y1²) = |a| cos α_x is a small-α_x approximation: α_z is the first
    // turn, about the horizontal z2 axis itself, so a horizontal error Δa_x2 tilts it by
    // Δa_x2 / |a| whatever α_x is (the printed form is off by the factor cos α_x, 13 % at 30°).
    const double dax = std::asin(da_2.z() / std::hypot(a.z(), a.y()));
    const double daz = -std::asin(da_2.x() / a.norm());
    // (26): the east drift over the horizontal rate
    const double day =
        -std::asin(truth.eps3_sigma.z() / std::hypot(sol.omega_8.x(), sol.omega_8.z()));
    m.alpha_rad = Vec3(dax, day, daz);
    m.alpha_actual_rad = alpha0_rad - sol.beta_rad;
    // (28) read from the rotation meaning (the printed S_e has its conjugates swapped): the
    // estimated body frame is frame 3 turned by S_N ∘ S_β, the true one by S_N ∘ S_α, so
    // S_e = S_N ∘ S_β ∘ S̃_α ∘ S̃_N is the turn, about frame-3 axes, from the true attitude to the
    // estimated one, and δε̂_3 = S̃_e ∘ Ω_3 ∘ S_e − Ω_3 to first order in the drifts.
    const Quat s_n = site.q_3_0;
    const Quat s_e = s_n * sol.q_0_1 * truth.q_0_1.conjugate() * s_n.conjugate();
    const Vec3 omega_3 = site.omega_3;
    m.eps3_exact_radps = to_turned(s_e, omega_3) - omega_3;
    m.eps3_exact_radps.z() = 0.0;
    // (29) with δα_3 the small rotation of S_e in frame 3 (the table's row (29)): the printed
    // δα_x3, δα_z3 in terms of δα_x, δα_z hold for a vertical body only; with α_z of 30-60° the
    // α_x turn is about a tilted axis, so δα_3 is taken from S_e itself.
    m.alpha3_rad = rotation_vector(s_e);
    m.eps3_radps =
        Vec3(site.omega_up() * m.alpha3_rad.z(), -site.omega_north() * m.alpha3_rad.z(), 0.0);
    m.eps3_actual_radps = truth.eps3_sigma - sol.eps3_radps;
    m.eps3_actual_radps.z() = 0.0;
    return m;
}

}  // namespace sinsalign
