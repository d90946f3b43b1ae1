#include "sinsalign/estimator/methods/luenberger.hpp"

namespace sinsalign {

LuenbergerAlignment::LuenbergerAlignment(const AlignmentConfig& config, const Site& site)
    : site_(site), gains_(design_observer_gains(config.observer, site.g_mps2)) {}

void LuenbergerAlignment::start(const AnalyticSolution& coarse) noexcept {
    const Vec3& b = coarse.beta_rad;
    level_.start(turn_z(b.z()) * turn_x(b.x()), coarse.delta_ay0_mps2);
    azimuth_.start(turn_y(b.y()), Eigen::Vector2d(coarse.eps3_radps.x(), coarse.eps3_radps.y()));
}

void LuenbergerAlignment::step(const RateSample& s) noexcept {
    const Vec3 a_1 = s.rate.tail<3>().matrix();
    const Vec3 w_1 = s.rate.head<3>().matrix();
    level_.step(site_, a_1, gains_, s.dt_s);
    azimuth_.step(site_, w_1, level_.p(), gains_, s.dt_s);
}

MethodEstimate LuenbergerAlignment::estimate() const noexcept {
    MethodEstimate e;
    const Eigen::Vector2d tilt = level_.tilt();
    e.alpha_rad = Vec3(tilt[0], azimuth_.azimuth(), tilt[1]);
    e.eps3_radps = azimuth_.eps5();
    e.delta_ay0_mps2 = level_.delta_ay0();
    return e;
}

}  // namespace sinsalign
