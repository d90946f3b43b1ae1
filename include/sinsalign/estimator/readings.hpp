// What flows from the sensors to the estimator: the six channels of one T1 tick, as cumulative
// pulse counts (5) or as readings in physical units, and the per-tick source of them that every
// run reads from (a simulation, a recorded log, a Monte Carlo run: docs/architecture.md).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace sinsalign {

/// Six channels in a fixed order: gyro x, y, z (rad or rad/s), then accelerometer x, y, z
/// (m/s or m/s²), all in the instrument (body) frame 1.
using Array6 = Eigen::Array<double, 6, 1>;
/// Cumulative pulse counts of the six channels, the integers of (5).
using PulseCounts = std::array<std::int64_t, 6>;

/// A per-tick source of readings. next() fills the cumulative readings φ_1*, W_1* (rad, m/s,
/// = counts × nominal weights) at the end of the next T1 tick and returns false at the end of
/// the record. A source of pulse counts converts them with the nominal weights the estimator is
/// configured with (PulseWeights), never with the true ones.
class ReadingSource {
  public:
    virtual ~ReadingSource() = default;
    virtual bool next(Array6& cumulative) = 0;
};

}  // namespace sinsalign
