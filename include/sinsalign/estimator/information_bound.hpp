// The information (Cramér-Rao) bound of a static alignment under white sensor noise, and the map
// from mean body-frame readings to the seed's estimates with its Jacobian (docs/methods.md,
// "The information bound").
//
// On a fixed base every unknown the six readings can see is a function of the six mean readings
// r = (Ω_1^c, a_1^c): the analytic solution θ = f(r) of (14)-(27). With white rate noise of
// density N (per axis, independent) over a record T the mean of the readings is efficient,
// Cov r̂ = N²/T, and the bound is Cov θ̂ ≥ J (N²/T) Jᵀ, J = ∂f/∂r. In closed form (first order,
// Ω_h = Ω cos(φ+μ), Ω_v = Ω sin(φ+μ), σ_L = N_a/(g√T)):
//   level (small rotation about either horizontal axis):  σ_L = N_a / (g √T)
//   azimuth: σ_ψ² = (N_g²/T + Ω_v² σ_L²) / Ω_h²   (the east rate; the tilt about north leaks Ω_v)
//   ε_x3 (north): σ² = N_g²/T + Ω_v² σ_L²;  ε_y3 (up): σ² = N_g²/T + Ω_h² σ_L²
//   Δa_y0: σ = N_a / √T.
// Estimating ε_x3, ε_y3 as unknown constants costs the azimuth nothing: they are the north and
// vertical components, the azimuth lives in the east one, and the three are independent.
#pragma once

#include <Eigen/Core>

#include "sinsalign/core/earth.hpp"
#include "sinsalign/estimator/method.hpp"

namespace sinsalign {

/// The seed's six estimates (α_x, α_y, α_z, ε_x3, ε_y3, Δa_y0) as a vector.
using Estimate6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// θ = f(r): the analytic solution (14)-(27) of mean readings r = (Ω_1 rad/s, a_1 m/s²).
Estimate6 analytic_estimate_vector(const Site& site, const Array6& readings) noexcept;

/// J = ∂θ/∂r at r by central differences (steps 1e-10 rad/s, 1e-6 m/s²; α_y differences wrapped).
Matrix6 analytic_jacobian(const Site& site, const Array6& readings) noexcept;

/// The estimate of mean readings r with independent reading variances (rad²/s², m²/s⁴): θ = f(r)
/// and its covariance J diag(var) Jᵀ.
MethodEstimate estimate_from_readings(const Site& site, const Array6& readings,
                                      const Array6& reading_variance) noexcept;

/// The smallest standard deviations an unbiased estimator can reach.
struct InformationBound {
    /// σ of (α_x, α_y, α_z). Without an attitude (first overload) α_x and α_z are the small
    /// rotations about the two horizontal axes (σ_L); with one, the seed's Euler angles (the α_x
    /// turn is about the tilted x axis: σ(α_x) = σ_L / cos α_z).
    Vec3 alpha_rad = Vec3::Zero();
    Eigen::Vector2d eps3_radps = Eigen::Vector2d::Zero();  ///< σ of (ε_x3, ε_y3)
    double delta_ay0_mps2 = 0.0;                           ///< σ of Δa_y0
    double level_rad = 0.0;                                ///< σ_L = N_a/(g√T)
    double azimuth_rad = 0.0;                              ///< σ_ψ
    /// The whole bound J (N²/T) Jᵀ (second overload) or the closed form's covariance (first).
    Matrix6 covariance = Matrix6::Zero();
};

/// The closed forms above for white gyro noise arw (rad/√s) and accelerometer noise vrw
/// ((m/s)/√s) over a record of record_s seconds.
InformationBound information_bound(const Site& site, double arw_radprs, double vrw_mpsprs,
                                   double record_s);

/// The same in the seed's angles for a body at attitude alpha0 (α_x, α_y, α_z), from the
/// Jacobian of the analytic solution at the error-free readings.
InformationBound information_bound(const Site& site, const Vec3& alpha0_rad, double arw_radprs,
                                   double vrw_mpsprs, double record_s);

}  // namespace sinsalign
