// Parameters of the launcher's physical sway (docs/sway.md); the motion itself is in sway.hpp.
#pragma once

#include "sinsalign/core/quaternion.hpp"

namespace sinsalign {

struct SwayParams {
    Vec3 amplitude_rad = Vec3::Zero();   ///< a_i: harmonic sway about body axes x1, y1, z1
    double frequency_hz = 0.0;           ///< f (0: θ is the constant a_i sin φ_i)
    Vec3 phase_rad = Vec3::Zero();       ///< φ_i
    Vec3 lever_arm_m = Vec3::Zero();     ///< r: the sensors' position from the pivot, body axes
    Vec3 random_rms_rad = Vec3::Zero();  ///< random wind sway, RMS per axis
    double random_frequency_hz = 0.0;    ///< natural frequency of the second-order wind response
    double random_damping = 0.0;         ///< its damping ratio ζ
    /// True when the body moves at all (some amplitude or random RMS non-zero). A lever arm alone
    /// moves nothing.
    bool any() const noexcept;
};

}  // namespace sinsalign
