// Seeded samples of the envelope of issues 2-4 for the tests.
#pragma once

#include <cmath>

#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/random.hpp"
#include "sinsalign/sim/scenario.hpp"

namespace sinsalign::testing {

/// The seed's case (section 7), as scenarios/seed.toml holds it.
inline Scenario seed_scenario() {
    using namespace sinsalign::units;
    Scenario s;
    s.latitude_rad = deg_to_rad(45.0);
    s.azimuth_rad = deg_to_rad(45.0);
    s.alpha0_rad = Vec3(arcmin_to_rad(360), arcmin_to_rad(540), arcmin_to_rad(2820));
    s.accel.bias = Vec3::Constant(0.001);
    s.accel.scale_error = Vec3::Constant(2e-4);
    s.pulses.accel_mps = 1e-3;
    s.accel.disturbance = Vec3::Constant(2.934);
    s.gyro.bias = Vec3::Constant(degph_to_radps(0.134));
    s.gyro.scale_error = Vec3::Constant(2e-4);
    s.pulses.gyro_rad = arcsec_to_rad(0.1);
    s.gyro.disturbance = Vec3::Constant(degph_to_radps(4.512));
    s.disturbance_frequency_hz = 0.25;
    return s;
}

/// A random scenario of the envelope of issue 4: latitude ±70°, any launch azimuth, α_x, α_y
/// within ±30°, α_z 0-60°, biases up to 5e-3 m/s², drifts up to 0.67 °/h, scale errors up to 1e-3,
/// disturbance frequency in [f_lo, f_hi] (log-uniform) with amplitudes up to the seed's on every
/// axis and any phases, pulse weights 1e-4…1e-3 m/s and 0.05…0.1″.
/// Drawn with the project's own generator (random.hpp): numbers that repeat on every standard
/// library.
inline Scenario envelope_scenario(Rng& rng, double f_lo = 0.25, double f_hi = 500.0) {
    using namespace sinsalign::units;
    const auto U = [&](double a, double b) { return rng.uniform(a, b); };
    Scenario s;
    s.latitude_rad = deg_to_rad(U(-70, 70));
    s.azimuth_rad = deg_to_rad(U(-180, 180));
    s.alpha0_rad = Vec3(deg_to_rad(U(-30, 30)), deg_to_rad(U(-30, 30)), deg_to_rad(U(0, 60)));
    for (int i = 0; i < 3; ++i) {
        s.accel.bias[i] = U(-5e-3, 5e-3);
        s.gyro.bias[i] = degph_to_radps(U(-0.67, 0.67));
        s.accel.scale_error[i] = U(-1e-3, 1e-3);
        s.gyro.scale_error[i] = U(-1e-3, 1e-3);
        s.accel.disturbance[i] = U(0, 2.934);
        s.gyro.disturbance[i] = degph_to_radps(U(0, 4.512));
        s.disturbance_phase_rad[i] = U(-kPi, kPi);
    }
    s.disturbance_frequency_hz = std::exp(U(std::log(f_lo), std::log(f_hi)));
    s.pulses.accel_mps = U(1e-4, 1e-3);
    s.pulses.gyro_rad = arcsec_to_rad(U(0.05, 0.1));
    return s;
}

/// Removes every sensor error and disturbance (pulse weights stay).
inline void remove_sensor_errors(Scenario& s) {
    s.accel.bias.setZero();
    s.gyro.bias.setZero();
    s.accel.scale_error.setZero();
    s.gyro.scale_error.setZero();
    s.accel.disturbance.setZero();
    s.gyro.disturbance.setZero();
}

}  // namespace sinsalign::testing
