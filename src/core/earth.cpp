#include "sinsalign/core/earth.hpp"

#include <cmath>

namespace sinsalign {

Site make_site(const EarthConstants& earth, double latitude_rad, double azimuth_rad) {
    Site s;
    s.earth = earth;
    s.latitude_rad = latitude_rad;
    s.azimuth_rad = azimuth_rad;
    const double phi = latitude_rad;
    s.mu_rad = 0.5 * earth.eccentricity_sq * std::sin(2.0 * phi);
    const double sphi = std::sin(phi);
    s.g_mps2 = earth.g_equator_mps2 * (1.0 + earth.gravity_beta * sphi * sphi);
    s.radius_m = earth.semi_major_axis_m * (1.0 - s.mu_rad);
    s.q_7_3 = turn_z(-s.mu_rad);
    s.q_3_0 = turn_y(-azimuth_rad);
    s.q_7_0 = s.q_7_3 * s.q_3_0;
    s.omega_7 = earth.omega_radps * Vec3(std::cos(phi), std::sin(phi), 0.0);
    s.omega_3 = to_turned(s.q_7_3, s.omega_7);
    s.omega_0 = to_turned(s.q_7_0, s.omega_7);
    s.a_0 = Vec3(0.0, s.g_mps2, 0.0);
    const Vec3 r_7(0.0, s.radius_m, 0.0);
    s.centripetal_0 = to_turned(s.q_7_0, s.omega_7.cross(s.omega_7.cross(r_7)));
    s.gravitation_0 = -s.a_0 + s.centripetal_0;
    s.velocity_0 = to_turned(s.q_7_0, s.omega_7.cross(r_7));
    return s;
}

}  // namespace sinsalign
