// The attitude in engineers' terms: the body's attitude relative to the local North-East-Down
// frame, its ZYX Euler angles (yaw, pitch, roll) and, for the rocket, the elevation and azimuth
// of its longitudinal axis y1 and the roll about it. No I/O; definitions and a worked example
// in docs/cli.md ("Attitude in NED").
//
// NED from the geographic frame 3 (x north, y up, z east): N = x3, E = z3, D = −y3. The matrix
// taking frame-3 components to NED components, rows N, E, D = (1 0 0; 0 0 1; 0 −1 0), has
// determinant +1: it is the rotation X(−90°), a proper rotation.
#pragma once

#include "sinsalign/core/earth.hpp"
#include "sinsalign/core/quaternion.hpp"

namespace sinsalign {

/// The turn from frame 3 to NED as an Eigen quaternion: v_NED = q v_3 q*, i.e. X(−90°).
Quat q_ned_3();

/// The body's attitude in NED, scalar first: v_NED = q v_body q* (the rotation taking body-1
/// components to NED components; in the project's naming, the body is NED turned by q).
/// q_0_1 is S_α (or its estimate M_α, S_β): q_ned_body = X(−90°) ∘ S_N ∘ q_0_1 with S_N =
/// site.q_3_0. Returned with a non-negative scalar part (q and −q are the same turn).
Quat q_ned_body(const Site& site, const Quat& q_0_1);

/// ZYX Euler angles (yaw ψ, pitch θ, roll φ) in radians of the body axes x1, y1, z1 relative to
/// NED: body = NED turned by ψ about D, then by θ about the new E (y), then by φ about the new x,
/// i.e. R_ned_body = R_z(ψ) R_y(θ) R_x(φ). ψ in (−π, π], θ in [−π/2, π/2], φ in (−π, π].
/// At θ = ±90° (x1 vertical) roll is set to 0 and the whole turn about the vertical goes to yaw.
Vec3 euler_ned_rad(const Quat& q_ned_body);

/// Estimate minus truth of the ZYX angles (yaw, pitch, roll) of two attitudes, each difference
/// wrapped into (−π, π]: a heading error of +1′ is an estimate turned 1′ clockwise seen from above
/// (towards east from north), a pitch error of +1′ one whose x1 points 1′ higher, a roll error of
/// +1′ one turned 1′ further about x1 (right side down).
Vec3 euler_ned_difference_rad(const Quat& q_ned_estimate, const Quat& q_ned_truth);

/// ∂(yaw, pitch, roll)/∂(α_x, α_y, α_z) of the body at S_α = body_turn(α) on the site's launch
/// frame, by central differences (steps 1e-6 rad, yaw and roll differences wrapped): the map of a
/// covariance of the seed's angles α to one of the NED angles, C_ned = J C_α Jᵀ.
Eigen::Matrix3d euler_ned_jacobian(const Site& site, const Vec3& alpha_rad);

/// The inverse of euler_ned_rad: Z(ψ) ∘ Y(θ) ∘ X(φ) from (ψ, θ, φ).
Quat q_ned_body_from_euler(const Vec3& yaw_pitch_roll_rad);

/// The rocket's longitudinal axis y1 in NED, radians.
struct RocketAxis {
    /// Angle of y1 above the horizontal plane, [−π/2, π/2].
    double elevation_rad = 0.0;
    /// Azimuth of y1's horizontal projection from north towards east, [0, 2π).
    double azimuth_rad = 0.0;
    /// Roll about y1: the angle from the upward unit vector r that lies in the vertical plane
    /// containing y1 and is perpendicular to y1, to the body axis x1, positive by the right-hand
    /// rule about y1: roll = atan2((r × x1)·y1, r·x1), (−π, π]. Zero when x1 lies in that vertical
    /// plane on its upper side (α_x = 0 in S_α = Y(α_y) ∘ Z(α_z) ∘ X(α_x) with α_z > 0).
    double roll_rad = 0.0;
};

/// Elevation, azimuth and roll of the axis y1 of a body with attitude q_ned_body. When y1 is
/// vertical (horizontal part below 1e-12) the vertical plane is undefined; the values returned
/// are then the limit of a small tilt towards −x1: azimuth that of x1's horizontal direction
/// plus π, roll 0 (for y1 straight down: azimuth that of x1, roll 0).
RocketAxis rocket_axis(const Quat& q_ned_body);

}  // namespace sinsalign
