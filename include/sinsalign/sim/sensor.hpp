// Sensor model: static outputs (2), error projections (4), scale-error reading (5) and the
// totals (12)-(13). The time-domain chain (3), (5) lives in sensor_sim.hpp.
#pragma once

#include "sinsalign/core/earth.hpp"
#include "sinsalign/sim/scenario.hpp"

namespace sinsalign {

/// Static truth of a stationary body: what the sensors see and the error vectors of (4), (12).
struct StaticTruth {
    Quat q_0_1;           ///< S_α: frame 1 (body) is frame 0 (launch) turned by it, eq. (2)
    Vec3 a_1n;            ///< a_1n = S̃_α ∘ a_0 ∘ S_α, nominal specific force, body, m/s²
    Vec3 omega_1n;        ///< Ω_1n = S̃_α ∘ Ω_0 ∘ S_α, nominal Earth rate, body, rad/s
    Vec3 a_1s;            ///< a_1S = a_1n + Δa_1, eq. (2)
    Vec3 omega_1s;        ///< Ω_1S = Ω_1n + ε_1, eq. (2)
    Vec3 a_1c;            ///< a_1^c: the mean reading, a_1S / (1 + δK_m^W), eq. (5), (12)
    Vec3 omega_1c;        ///< Ω_1^c: the mean reading, Ω_1S / (1 + δK_m^φ)
    Vec3 delta_a1_sigma;  ///< Δa_1^Σ = a_1^c − a_1n (13), body
    Vec3 eps1_sigma;      ///< ε_1^Σ = Ω_1^c − Ω_1n (13), body
    Vec3 delta_a0;        ///< Δa_0 = S_α ∘ Δa_1 ∘ S̃_α (4), launch frame
    Vec3 eps0;            ///< ε_0 (4)
    Vec3 eps3;            ///< ε_3 (4), geographic frame
    Vec3 delta_a3;        ///< Δa_3 (4)
    Vec3 delta_a0_sigma;  ///< Δa_0^Σ = a_0^c − a_0 (12)
    Vec3 delta_a3_sigma;  ///< Δa_3^Σ (12)
    Vec3 eps0_sigma;      ///< ε_0^Σ = Ω_0^c − Ω_0 (12)
    Vec3 eps3_sigma;      ///< ε_3^Σ (12)
};

/// The reading of a pulse sensor with scale error δK_m: the true value divided by (1 + δK_m),
/// i.e. times (1 − δK_0) with δK_0 = δK_m / (1 + δK_m) (SEED-NOTES: the printed sign of (12) is
/// the opposite).
inline Vec3 scale_reading(const Vec3& true_value, const Vec3& scale_error) {
    return true_value.cwiseQuotient(Vec3::Ones() + scale_error);
}

/// Eqs (2), (4), (12), (13) for body orientation alpha0 = (α_x, α_y, α_z).
/// The totals are exact: Δa_1^Σ = a_1^c − a_1n includes the product δK_0·Δa_1 that (13) drops
/// (at most 5e-6 m/s² in the envelope of issue 2; the seed's digits are the same either way).
StaticTruth static_truth(const Site& site, const Vec3& alpha0_rad, const TriadErrors& accel,
                         const TriadErrors& gyro);

inline StaticTruth static_truth(const Scenario& s) {
    return static_truth(s.site(), s.alpha0_rad, s.accel, s.gyro);
}

}  // namespace sinsalign
