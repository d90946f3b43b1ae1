// The seed's method (sections 4-5): the leveling observer with the vertical accelerometer error
// (30)-(34) and the azimuth observer with the drift projections (35)-(38), as an
// AlignmentMethod. The observers themselves are in observers.hpp; the pipeline smooths (40)-(41)
// and averages (42)-(43) their estimates χ (39).
#pragma once

#include "sinsalign/estimator/config.hpp"
#include "sinsalign/estimator/methods/copyable.hpp"
#include "sinsalign/estimator/observers.hpp"

namespace sinsalign {

class LuenbergerAlignment final : public CopyableMethod<LuenbergerAlignment> {
  public:
    LuenbergerAlignment(const AlignmentConfig& config, const Site& site);

    std::string_view name() const noexcept override { return "luenberger"; }
    TimeLine time_line() const noexcept override { return TimeLine::smooth_and_average; }
    void start(const AnalyticSolution& coarse) noexcept override;
    void step(const RateSample& s) noexcept override;
    /// χ of (39): α̂_x, α̂_z from P (33), α̂_y from Λ (37), ε̂_x5, ε̂_y5 (38), Δâ_y0 (34).
    MethodEstimate estimate() const noexcept override;

    const LevelingObserver& leveling() const noexcept { return level_; }
    const AzimuthObserver& azimuth() const noexcept { return azimuth_; }

  private:
    Site site_;
    ObserverGains gains_;
    LevelingObserver level_;
    AzimuthObserver azimuth_;
};

}  // namespace sinsalign
