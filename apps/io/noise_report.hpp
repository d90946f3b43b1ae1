// `sinsalign noise LOG` (issue 24, docs/noise.md): a static record read from any log format the
// tool reads, its overlapping Allan deviation per channel and the fitted noise terms, reported as
// a table, JSON and CSV, and the [kalman] assumptions they give (`init --noise-from LOG`).
// Units at this edge: °/√h, °/h, °/h/√h, arcsec for the gyros; m/s/√h, m/s², m/s²/√h, m/s for
// the accelerometers.
#pragma once

#include <array>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "io/sensor_log.hpp"
#include "sinsalign/estimator/allan.hpp"

namespace sinsalign::io {

/// What to read: the log, its format, an optional scenario or configuration (the sampling
/// period, the pulse weights, the [imu] axes), and the window of the record (s after its start;
/// tick n is at n·T1).
struct NoiseInput {
    std::string log;
    LogFormat format = LogFormat::automatic;
    std::string config;  ///< "" = none: the log's metadata must give t1_s (and the weights)
    double from_s = 0.0;
    double to_s = std::numeric_limits<double>::infinity();
    /// --window auto: the window is the longest stretch of at least kAutoWindowMin_s free of
    /// refused motion (LogChecker::longest_static_stretch, as `align --window auto` finds it),
    /// inside from_s/to_s. Needs `config` (the site the static checks compare with).
    bool auto_window = false;
};

/// The record's curves and fits, SI; channels gyro x, y, z, accelerometer x, y, z.
struct NoiseReport {
    std::string log;
    std::string format;
    double t1_s = 0.0;
    long ticks = 0;  ///< ticks in the window
    double from_s = 0.0, to_s = 0.0;
    std::string window = "given";          ///< "auto" (--window auto), "given" or "whole"
    std::array<double, 6> pulse_weight{};  ///< rad, m/s; 0 = none found
    std::string pulse_weight_source;       ///< "configuration", "metadata", "detected"
    std::vector<AllanCurve> curves;        ///< 6
    std::vector<NoiseFit> fits;            ///< 6
    std::vector<std::string> warnings;
};

/// Reads the window of the log and fits each channel. Throws InputError for a damaged log, a
/// window outside it, or a period that neither the configuration nor the metadata gives.
NoiseReport measure_noise(const NoiseInput& in);

/// The [kalman] assumptions of a record: per triad the largest white noise of the three axes
/// and the largest Gauss-Markov bias (its correlation time); a rate random walk K without a GM
/// becomes the GM of the same low-T behaviour over the record, σ = K √(L/2), τc = L.
struct KalmanFromNoise {
    double gyro_arw_deg_rth = 0.0, accel_vrw_mps_rth = 0.0;
    double gyro_bias_instability_degph = 0.0, gyro_bias_correlation_s = 0.0;
    double accel_bias_instability_mps2 = 0.0, accel_bias_correlation_s = 0.0;
};
KalmanFromNoise kalman_from_noise(const NoiseReport& r);

/// The [kalman] table of those assumptions, commented (for `init --noise-from`).
std::string kalman_toml(const NoiseReport& r);

/// JSON: the record, `gyro` and `accel` (three numbers per key, the log's axes; null where a term
/// is not in the fitted model), the Allan curves, `kalman`, `warnings`.
nlohmann::ordered_json noise_json(const NoiseReport& r);

/// The table: one row per channel.
void print_noise_table(std::ostream& os, const NoiseReport& r);

/// The curves: tau_s, then the Allan deviation and the fitted model of each channel.
void write_noise_csv(std::ostream& os, const NoiseReport& r);

}  // namespace sinsalign::io
