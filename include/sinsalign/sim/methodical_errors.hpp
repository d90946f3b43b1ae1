// Methodical errors of the analytic solution, (20), (26), (28)-(29): the seed's formulas next to
// the actual errors against the simulated truth. Simulation side (it needs the truth).
#pragma once

#include "sinsalign/estimator/analytic.hpp"
#include "sinsalign/sim/sensor.hpp"

namespace sinsalign {

/// Methodical errors of the analytic solution: formulas of the seed next to the actual errors.
struct MethodErrors {
    Vec3 alpha_rad;          ///< δα = α(0) − β predicted: x, z by (20), y by (26)
    Vec3 alpha_actual_rad;   ///< α(0) − β, actual
    Vec3 alpha3_rad;         ///< δα_3: the attitude error as a small rotation in frame 3, (29)
    Vec3 eps3_exact_radps;   ///< δε̂_3 by the exact projection formula (28) (z component 0)
    Vec3 eps3_radps;         ///< δε̂_3 = ε_3^Σ − ε̂_3^c predicted by (29) (z component 0)
    Vec3 eps3_actual_radps;  ///< ε_3^Σ − ε̂_3^c, actual (z component 0)
};

MethodErrors method_errors(const Site& site, const Vec3& alpha0_rad, const StaticTruth& truth,
                           const AnalyticSolution& sol);

}  // namespace sinsalign
