#include "sinsalign/sim/sensor.hpp"

namespace sinsalign {

StaticTruth static_truth(const Site& site, const Vec3& alpha0_rad, const TriadErrors& accel,
                         const TriadErrors& gyro) {
    StaticTruth t;
    t.q_0_1 = body_turn(alpha0_rad);
    // (2)
    t.a_1n = to_turned(t.q_0_1, site.a_0);
    t.omega_1n = to_turned(t.q_0_1, site.omega_0);
    t.a_1s = t.a_1n + accel.bias;
    t.omega_1s = t.omega_1n + gyro.bias;
    // (5): the reading of a sensor whose pulse is (1 + δK_m) times nominal
    t.a_1c = scale_reading(t.a_1s, accel.scale_error);
    t.omega_1c = scale_reading(t.omega_1s, gyro.scale_error);
    // (13)
    t.delta_a1_sigma = t.a_1c - t.a_1n;
    t.eps1_sigma = t.omega_1c - t.omega_1n;
    // (4): body -> launch -> geographic
    t.delta_a0 = to_base(t.q_0_1, accel.bias);
    t.eps0 = to_base(t.q_0_1, gyro.bias);
    t.delta_a3 = to_base(site.q_3_0, t.delta_a0);
    t.eps3 = to_base(site.q_3_0, t.eps0);
    // (12)
    t.delta_a0_sigma = to_base(t.q_0_1, t.a_1c) - site.a_0;
    t.eps0_sigma = to_base(t.q_0_1, t.omega_1c) - site.omega_0;
    t.delta_a3_sigma = to_base(site.q_3_0, t.delta_a0_sigma);
    t.eps3_sigma = to_base(site.q_3_0, t.eps0_sigma);
    return t;
}

}  // namespace sinsalign
