#include "sinsalign/core/earth.hpp"

#include <cmath>

namespace sinsalign {

Site make_site(const EarthConstants& earth, double latitude_rad, double azimuth_rad,
               double g_mps2) {
    Site s;
    s.earth = earth;
    s.latitude_rad = latitude_rad;
    s.azimuth_rad = azimuth_rad;
    const double phi = latitude_rad;
    s.mu_rad = 0.5 * earth.eccentricity_sq * std::sin(2.0 * phi);
    const double sphi = std::sin(phi);
    s.g_mps2 =
        g_mps2 > 0.0 ? g_mps2 : earth.g_equator_mps2 * (1.0 + earth.gravity_beta * sphi * sphi);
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

double geocentric_from_geodetic(double geodetic_rad, double eccentricity_sq) {
    double phi = geodetic_rad;
    for (int i = 0; i < 60; ++i) {  // contraction by e² ≈ 0.0067: 60 steps are far beyond an ulp
        const double next = geodetic_rad - 0.5 * eccentricity_sq * std::sin(2.0 * phi);
        if (next == phi) break;
        phi = next;
    }
    return phi;
}

double wgs84_normal_gravity(double geodetic_rad, double height_m) {
    constexpr double a = 6378137.0;            // semi-major axis, m
    constexpr double f = 1.0 / 298.257223563;  // flattening
    constexpr double e2 = 6.69437999013e-3;    // first eccentricity squared
    constexpr double gamma_e = 9.7803253359;   // normal gravity at the equator, m/s²
    constexpr double k = 1.93185265241e-3;     // Somigliana's constant
    constexpr double m = 3.44978650684e-3;     // ω² a² b / GM
    const double s2 = std::sin(geodetic_rad) * std::sin(geodetic_rad);
    const double gamma = gamma_e * (1.0 + k * s2) / std::sqrt(1.0 - e2 * s2);
    return gamma * (1.0 - 2.0 / a * (1.0 + f + m - 2.0 * f * s2) * height_m +
                    3.0 * height_m * height_m / (a * a));
}

}  // namespace sinsalign
