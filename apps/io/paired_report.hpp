// `compare FILE --runs N --seed S [--set KEY=V1,... [--zip]]` (issue 24): every method on the
// same Monte Carlo runs (run k of seed S draws the same instrument and the same noise whatever
// the method), per point of the edited keys: each method's spread of the heading, pitch and roll
// errors with 95 % confidence intervals, its own prediction where it has one, the best method by
// heading and the paired differences against it with their confidence intervals.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "io/scenario_edit.hpp"
#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign::io {

/// One method's campaign at one point; NED errors heading, pitch, roll (rad).
struct MethodSpread {
    std::string method;
    Campaign campaign;
    std::array<ErrorStats, 3> ned{};
    std::array<std::array<double, 2>, 3> std_ci95{};  ///< 95 % interval of each σ
    bool predicted = false;                           ///< a prediction of its own
    std::array<double, 3> predicted_std{};            ///< heading, pitch, roll (rad)
    std::string prediction_source;                    ///< "chain model", "none"
};

/// method minus `versus` on the same runs: the rms of the heading errors, and the mean error.
struct PairedDifference {
    std::string method, versus;
    double rms_difference = 0.0;       ///< rms_m − rms_v, rad
    std::array<double, 2> rms_ci95{};  ///< its 95 % interval (from the paired squares)
    double mean_difference = 0.0;      ///< mean of e_m − e_v, rad
    std::array<double, 2> mean_ci95{};
};

struct PairedPoint {
    EditedPoint point;
    std::vector<MethodSpread> methods;
    std::string best;                           ///< least heading rms
    std::vector<PairedDifference> differences;  ///< every other method against the best
};

/// The 95 % interval of a standard deviation s of n normal samples (chi-square quantiles by the
/// Wilson-Hilferty approximation, within 0.1 % for n ≥ 10).
std::array<double, 2> std_interval95(double s, long n);

/// Runs every method's campaign on the point (threads workers each) and compares them.
PairedPoint run_paired_point(const EditedPoint& p, const std::vector<std::string>& methods,
                             long runs, std::uint64_t seed, int threads);

nlohmann::ordered_json paired_json(const std::vector<PairedPoint>& points,
                                   const std::vector<EditAxis>& axes, long runs,
                                   std::uint64_t seed);
void print_paired_table(std::ostream& os, const std::vector<PairedPoint>& points, long runs,
                        std::uint64_t seed);
/// One row per point and method.
void write_paired_csv(std::ostream& os, const std::vector<PairedPoint>& points,
                      const std::vector<EditAxis>& axes);

}  // namespace sinsalign::io
