#include "sinsalign/estimator/analytic.hpp"

#include <cmath>

namespace sinsalign {

AnalyticSolution analytic_alignment(const Site& site, const Vec3& a_1c, const Vec3& omega_1c) {
    AnalyticSolution s;
    // (17), (18): the tilts from the direction of the measured specific force.
    const Eigen::Vector2d tilt = tilt_from_vertical(a_1c);
    const double bx = tilt[0];
    const double bz = tilt[1];
    // (15), (19)
    s.a_norm_mps2 = a_1c.norm();
    s.delta_ay0_mps2 = s.a_norm_mps2 - site.g_mps2;
    // (21)-(22): Ω_8 = B ∘ Ω_1 ∘ B̃ with B = S_N ∘ Z(β_z) ∘ X(β_x): frame 1 is frame 8 turned by B.
    const Quat q_8_1 = site.q_3_0 * turn_z(bz) * turn_x(bx);
    s.omega_8 = to_base(q_8_1, omega_1c);
    // (24), (25)
    const double by = std::atan2(s.omega_8.z(), s.omega_8.x());
    s.beta_rad = Vec3(bx, by, bz);
    // (27): back into frame 3
    s.omega_9 = to_base(turn_y(by), s.omega_8);
    s.eps3_radps = Vec3(s.omega_9.x() - site.omega_north(), s.omega_9.y() - site.omega_up(), 0.0);
    s.q_0_1 = body_turn(s.beta_rad);
    return s;
}

}  // namespace sinsalign
