// `sinsalign init --imu GRADE` (issue 24): simulation scenarios of real set-ups from data-sheet
// values of four IMU grades, a geodetic site and the launcher's azimuth and elevation in plain
// angles. The values are typical of each grade (docs/scenario.md, "IMU presets"); the template
// says where each comes from, so that a user replaces them with the data sheet of their IMU.
#pragma once

#include <string>

namespace sinsalign::cli {

/// One grade's data-sheet values in the data sheets' units.
struct ImuPreset {
    const char* name;
    const char* example;            ///< what kind of sensors
    double gyro_bias_degph;         ///< bias (in-run repeatability), 1σ, °/h
    double gyro_arw_deg_rth;        ///< angle random walk, °/√h
    double gyro_instability_degph;  ///< bias instability, °/h
    double accel_bias_ug;           ///< bias, 1σ, µg
    double accel_vrw_ug_rhz;        ///< velocity random walk, µg/√Hz
    double accel_instability_ug;    ///< bias instability, µg
    double correlation_s;           ///< the bias instabilities' correlation time, s
    double gyro_quantum_arcsec;     ///< angle pulse weight
    double accel_quantum_mps;       ///< velocity pulse weight
};

/// The preset of a grade name (navigation, tactical, industrial, consumer); nullptr otherwise.
const ImuPreset* find_imu_preset(const std::string& name);

/// The set-up of `init --imu`: a geodetic latitude (deg), the launcher's azimuth (deg from north
/// towards east) and elevation of the rocket axis above the horizontal (deg), the record (s).
struct SetUp {
    double geodetic_latitude_deg = 45.0;
    double azimuth_deg = 0.0;
    double elevation_deg = 60.0;
    double duration_s = 600.0;
};

/// The scenario text; throws InputError for a set-up outside the envelope (latitude beyond 80°,
/// elevation outside (10°, 90°]).
std::string preset_scenario(const ImuPreset& p, const SetUp& u);

/// The geocentric latitude φ of a geodetic one φ + μ(φ), μ = 0.5 e² sin 2φ (eq. (1)), rad.
double geocentric_from_geodetic(double geodetic_rad, double e2);

}  // namespace sinsalign::cli
