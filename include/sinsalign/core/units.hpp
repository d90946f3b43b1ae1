// Units at the edges. Internally everything is SI and radians; these convert the file and table
// units (degrees, arcmin, arcsec, °/h) once, here.
#pragma once

#include <numbers>

namespace sinsalign::units {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kRadPerDeg = kPi / 180.0;
inline constexpr double kRadPerArcmin = kRadPerDeg / 60.0;
inline constexpr double kRadPerArcsec = kRadPerDeg / 3600.0;
inline constexpr double kRadpsPerDegph = kRadPerDeg / 3600.0;  ///< 1 °/h in rad/s

constexpr double deg_to_rad(double v) { return v * kRadPerDeg; }
constexpr double rad_to_deg(double v) { return v / kRadPerDeg; }
constexpr double arcmin_to_rad(double v) { return v * kRadPerArcmin; }
constexpr double rad_to_arcmin(double v) { return v / kRadPerArcmin; }
constexpr double arcsec_to_rad(double v) { return v * kRadPerArcsec; }
constexpr double rad_to_arcsec(double v) { return v / kRadPerArcsec; }
constexpr double degph_to_radps(double v) { return v * kRadpsPerDegph; }
constexpr double radps_to_degph(double v) { return v / kRadpsPerDegph; }
/// °/√h -> rad/√s (angle random walk)
constexpr double deg_rth_to_rad_rts(double v) { return v * kRadPerDeg / 60.0; }
/// m/s/√h -> m/s/√s (velocity random walk)
constexpr double mps_rth_to_mps_rts(double v) { return v / 60.0; }

}  // namespace sinsalign::units
