#include "sinsalign/sim/simulation.hpp"

#include "sinsalign/sim/dispersion.hpp"

namespace sinsalign {

AlignmentRun static_run(const Scenario& s) {
    AlignmentRun run;
    const Site site = s.site();
    run.truth = static_truth(site, s.alpha0_rad, s.accel, s.gyro);
    run.analytic = analytic_alignment(site, run.truth.a_1c, run.truth.omega_1c);
    run.method = method_errors(site, s.alpha0_rad, run.truth, run.analytic);
    run.truth_hand_over_q_0_1 = run.truth.q_0_1;
    return run;
}

SensorSimulator make_sensors(const Scenario& s, const StaticTruth& truth, std::uint64_t seed,
                             long run_index) {
    SensorSimulator sim(s.config(), s.truth(), truth);
    if (s.random.any()) sim.add_random_errors(s.random, noise_stream(s, seed, run_index));
    if (s.sway.any()) sim.add_sway(s.sway, s.site(), truth.q_0_1, sway_seed(seed, run_index));
    return sim;
}

Rng noise_stream(const Scenario& s, std::uint64_t seed, long run_index) {
    Rng rng(run_stream_seed(seed, static_cast<std::uint64_t>(run_index)));
    (void)sample_dispersion(s, rng);
    return rng;
}

AlignmentRun simulate_alignment(const Scenario& s, const RunOptions& o) {
    AlignmentRun run = static_run(s);
    SimulatedSource source(make_sensors(s, run.truth, o.seed, o.run_index));
    Aligner aligner(s.config(), o.method);
    if (o.keep_history) aligner.keep_history();
    if (o.measure_noise) aligner.measure_noise();
    run_pipeline(aligner, source, s.timing.ticks_t1());
    run.filter = aligner.result();
    run.truth_hand_over_q_0_1 = source.simulator().attitude();
    run.history = aligner.take_history();
    return run;
}

ComparisonRun compare_methods(const Scenario& s, const std::vector<std::string>& methods,
                              const RunOptions& o) {
    ComparisonRun c;
    c.truth = static_run(s);
    SimulatedSource source(make_sensors(s, c.truth.truth, o.seed, o.run_index));
    Aligner aligner(s.config(), methods);
    if (o.keep_history) aligner.keep_history();
    if (o.measure_noise) aligner.measure_noise();
    run_pipeline(aligner, source, s.timing.ticks_t1());
    c.truth.truth_hand_over_q_0_1 = source.simulator().attitude();
    for (std::size_t i = 0; i < aligner.method_count(); ++i) {
        c.estimates.push_back(aligner.result(i));
        if (o.keep_history) c.histories.push_back(aligner.take_history(i));
    }
    return c;
}

}  // namespace sinsalign
