#include "sinsalign/sim/dispersion.hpp"

#include <numbers>
#include <string>
#include <vector>

namespace sinsalign {

DispersedValues nominal_values(const Scenario& s) {
    DispersedValues v;
    v.accel_bias_mps2 = s.accel.bias;
    v.gyro_drift_radps = s.gyro.bias;
    v.accel_scale_error = s.accel.scale_error;
    v.gyro_scale_error = s.gyro.scale_error;
    v.alpha0_rad = s.alpha0_rad;
    v.phase_rad = s.disturbance_phase_rad;
    return v;
}

DispersedValues sample_dispersion(const Scenario& s, Rng& rng) noexcept {
    const Dispersion& d = s.dispersion;
    DispersedValues v = nominal_values(s);
    const auto spread = [&rng](Vec3& value, const Vec3& sigma) {
        for (int i = 0; i < 3; ++i) {
            const double n = rng.normal();  // drawn even when σ = 0: a fixed number of draws
            if (sigma[i] > 0.0) value[i] += sigma[i] * n;
        }
    };
    spread(v.accel_bias_mps2, d.accel_bias_sigma_mps2);
    spread(v.gyro_drift_radps, d.gyro_drift_sigma_radps);
    spread(v.accel_scale_error, d.accel_scale_sigma);
    spread(v.gyro_scale_error, d.gyro_scale_sigma);
    spread(v.alpha0_rad, d.alpha0_sigma_rad);
    if (d.alpha0_sigma_rad.y() > 0.0) v.alpha0_rad.y() = wrap_pi(v.alpha0_rad.y());
    for (int i = 0; i < 3; ++i) {
        const double u = rng.uniform(-std::numbers::pi, std::numbers::pi);
        if (d.phase_uniform) v.phase_rad[i] = u;
    }
    return v;
}

Scenario apply_dispersion(const Scenario& nominal, const DispersedValues& v,
                          std::uint64_t campaign_seed, long run_index) {
    Scenario s = nominal;
    s.accel.bias = v.accel_bias_mps2;
    s.gyro.bias = v.gyro_drift_radps;
    s.accel.scale_error = v.accel_scale_error;
    s.gyro.scale_error = v.gyro_scale_error;
    s.alpha0_rad = v.alpha0_rad;
    s.disturbance_phase_rad = v.phase_rad;
    Scenario drawn = s;  // the run's values; its spreads were judged on the nominal one
    drawn.dispersion = Dispersion{};
    const std::vector<Violation> bad = validate(drawn);
    if (bad.empty()) return s;
    std::string m = "Monte Carlo run " + std::to_string(run_index) + " of seed " +
                    std::to_string(campaign_seed) + " drew values outside the envelope: ";
    for (std::size_t i = 0; i < bad.size(); ++i)
        m += (i ? "; " : "") + bad[i].key + " = " + bad[i].value + ": " + bad[i].allowed;
    throw DispersionError(m +
                          " (the nominal values with this run's draws; a smaller [dispersion] "
                          "spread keeps every run inside)");
}

}  // namespace sinsalign
