// The whole time-domain alignment: sensor chain (3)-(10), coarse start from the analytic
// solution, observers (30)-(38), smoothing (39)-(41), averaging (42)-(43) and the result
// (44)-(45). docs/observers.md describes the time line.
#pragma once

#include <vector>

#include "sinsalign/analytic.hpp"
#include "sinsalign/filters.hpp"
#include "sinsalign/observers.hpp"
#include "sinsalign/sensor_chain.hpp"

namespace sinsalign {

/// χ of (39), extended by a sixth component: (α̂_x, α̂_y, α̂_z, ε̂_x5, ε̂_y5, Δâ_y0). The seed
/// smooths and averages five; Δâ_y0 gets the same treatment (docs/observers.md).
using Chi = Eigen::Array<double, 6, 1>;

/// One row of the 20 Hz history.
struct HistoryRow {
    double t_s = 0.0;
    Array6 rate;  ///< (9) outputs: Ω_1^Φ (rad/s), a_1^Φ (m/s²)
    Chi chi;      ///< raw estimates (39)
    Chi chi_f;    ///< smoothed (40)
    Chi mean;     ///< running mean (42); zero before the window
    bool observing = false;
};

/// The result of (44)-(45).
struct FilterResult {
    Vec3 alpha_rad;          ///< α̂(0) = (m_χ1, m_χ2, m_χ3) (44)
    Quat q_0_1;              ///< M_α = M_αy ∘ M_αz ∘ M_αx (44; printed order reversed)
    Vec3 eps3_radps;         ///< ε̂_3 = (m_χ4, m_χ5, 0) (45)
    Vec3 eps0_radps;         ///< ε̂_0 (45)
    Vec3 eps1_radps;         ///< ε̂_1 = M̃_α ∘ ε̂_0 ∘ M_α (45)
    double delta_ay0_mps2;   ///< Δâ_y0, averaged like χ (34)
    AnalyticSolution coarse; ///< the coarse start of the observers
    long averaged_steps = 0;
};

/// Runs an alignment on any source of per-tick cumulative readings.
class Aligner {
public:
    explicit Aligner(const Scenario& s);

    /// Feeds the cumulative readings (φ_1*, W_1* in rad and m/s, = counts × nominal weights) at
    /// the end of T1 tick n (n = 1, 2, ...). Returns true when a T step completed.
    bool tick(const Array6& cumulative) noexcept;
    /// Feeds cumulative pulse counts.
    bool tick(const PulseCounts& counts) noexcept;

    /// After the last tick: the result.
    FilterResult result() const;
    /// Records the 20 Hz history into `out` (reserved here for the whole run; not per tick).
    void record_history(std::vector<HistoryRow>* out);

    const Site& site() const noexcept { return site_; }
    const SeedFilters& filters() const noexcept { return filters_; }
    const Prefilter& prefilter() const noexcept { return pre_; }
    long steps() const noexcept { return pre_.steps(); }

private:
    void t_step() noexcept;
    void start_observers() noexcept;

    Scenario sc_;
    Site site_;
    SeedFilters filters_;
    Prefilter pre_;
    ObserverGains gains_;
    LevelingObserver level_;
    AzimuthObserver azimuth_;
    IirFilter<6> f_chi_;
    RunningMean<6> coarse_mean_;
    RunningMean<6> mean_;
    Array6 weights_;
    long coarse_from_step_ = 0, start_step_ = 0, average_from_step_ = 0;
    bool observing_ = false;
    AnalyticSolution coarse_{};
    Chi chi_ = Chi::Zero();
    std::vector<HistoryRow>* history_ = nullptr;
};

/// A simulated alignment of a scenario: truth, analytic solution and filter result.
struct AlignmentRun {
    StaticTruth truth;
    AnalyticSolution analytic;
    MethodErrors method;
    FilterResult filter;
};

/// Simulates the scenario's sensors for the whole run and aligns on them.
AlignmentRun simulate_alignment(const Scenario& s, std::vector<HistoryRow>* history = nullptr,
                                NoiseSource* noise = nullptr);

}  // namespace sinsalign
