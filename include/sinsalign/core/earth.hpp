// Earth model of eq. (1): gravity, Earth rate and the frames 7 (geocentric), 3 (geographic) and
// 0 (launch). Conventions: docs/conventions.md.
#pragma once

#include "sinsalign/core/quaternion.hpp"

namespace sinsalign {

/// Constants of eq. (1); the defaults are the seed's. The semi-major axis is not printed in the
/// seed: WGS-84's is used (it enters only the centripetal terms of (31), which cancel exactly
/// against the nominal-velocity term for a stationary launcher).
struct EarthConstants {
    double g_equator_mps2 = 9.780318;      ///< g_e^T, gravity at the equator
    double gravity_beta = 0.0053024;       ///< β of g = g_e (1 + β sin² φ)
    double omega_radps = 7.292e-5;         ///< Ω, Earth rate
    double eccentricity_sq = 0.0066937;    ///< e², first eccentricity squared
    double semi_major_axis_m = 6378137.0;  ///< a, semi-major axis (WGS-84)
};

/// The launch site, everything eq. (1) derives from φ and N.
struct Site {
    EarthConstants earth;
    double latitude_rad = 0.0;  ///< φ, geocentric latitude
    double azimuth_rad = 0.0;   ///< N, launch azimuth from north towards east

    double mu_rad = 0.0;    ///< μ = 0.5 e² sin 2φ: geodetic latitude is φ + μ
    double g_mps2 = 0.0;    ///< g = g_e (1 + β sin² φ)
    double radius_m = 0.0;  ///< R_3 = a (1 - μ) as printed under (31)
    Quat q_7_3;             ///< Z(-μ): frame 3 is frame 7 turned by it
    Quat q_3_0;             ///< S_N = Y(-N): frame 0 is frame 3 turned by it
    Quat q_7_0;             ///< Z(-μ) ∘ Y(-N)
    Vec3 omega_7;           ///< Ω_7 = Ω (cos φ, sin φ, 0), rad/s
    Vec3 omega_3;           ///< Ω_3 = Ω (cos(φ+μ), sin(φ+μ), 0), rad/s
    Vec3 omega_0;           ///< Ω_0, Earth rate in the launch frame, rad/s
    Vec3 a_0;               ///< a_0 = (0, g, 0): specific force of a body at rest, launch frame
    Vec3 centripetal_0;     ///< a_0^ц = Ω × (Ω × R), launch frame, m/s²
    Vec3 gravitation_0;     ///< g_0 = -a_0 + a_0^ц (31): gravitation, launch frame, m/s²
    Vec3 velocity_0;        ///< V_0^H: velocity of the launch point with the rotating Earth, m/s

    /// Horizontal (north) and vertical Earth-rate components Ω cos(φ+μ), Ω sin(φ+μ).
    double omega_north() const { return omega_3.x(); }
    double omega_up() const { return omega_3.y(); }
};

/// Builds the site of eq. (1) from the constants, the geocentric latitude and the launch azimuth.
/// `g_mps2` > 0 replaces (1)'s gravity (a site given by geodetic latitude and height: WGS-84
/// normal gravity, below); 0 keeps g = g_e (1 + β sin² φ).
Site make_site(const EarthConstants& earth, double latitude_rad, double azimuth_rad,
               double g_mps2 = 0.0);

/// The geocentric latitude φ of the seed's frames for a geodetic latitude: φ + μ(φ) = geodetic,
/// μ = 0.5 e² sin 2φ (1), solved by fixed-point iteration to the last bit.
double geocentric_from_geodetic(double geodetic_rad, double eccentricity_sq);

/// WGS-84 normal gravity (NIMA TR8350.2, eq. 4-1 and 4-3) at a geodetic latitude and a height
/// above the ellipsoid: Somigliana's closed form γ = γ_e (1 + k sin² φ) / √(1 − e² sin² φ) and
/// the second-order height term γ_h = γ [1 − 2/a (1 + f + m − 2 f sin² φ) h + 3 h²/a²].
double wgs84_normal_gravity(double geodetic_rad, double height_m);

}  // namespace sinsalign
