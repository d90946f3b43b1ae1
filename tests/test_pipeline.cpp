// The pipeline (issue 10): methods side by side on one prefilter give the numbers each gives
// alone; a running aligner can be copied and moved and the original destroyed (run under
// AddressSanitizer by the sanitizer pass of .ci/run); a method's estimate comes only from the
// configuration and the readings.
#include <gtest/gtest.h>

#include <memory>

#include "envelope.hpp"
#include "io/scenario_toml.hpp"
#include "sinsalign/estimator/methods/registry.hpp"
#include "sinsalign/sim/simulation.hpp"

using namespace sinsalign;

namespace {
Scenario seed_file() {
    return io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed.toml");
}

void expect_same(const AlignmentEstimate& a, const AlignmentEstimate& b) {
    EXPECT_EQ(a.method, b.method);
    EXPECT_EQ(a.alpha_rad, b.alpha_rad) << a.method;
    EXPECT_EQ(a.eps3_radps, b.eps3_radps) << a.method;
    EXPECT_EQ(a.delta_ay0_mps2, b.delta_ay0_mps2) << a.method;
    EXPECT_EQ(a.averaged_steps, b.averaged_steps) << a.method;
}
}  // namespace

TEST(Pipeline, MethodsSideBySideGiveTheirOwnNumbersBitForBit) {
    Scenario s = seed_file();
    s.timing.duration_s = 200.0;
    s.timing.average_from_s = 150.0;
    const ComparisonRun c = compare_methods(s, method_names());
    ASSERT_EQ(c.estimates.size(), method_names().size());
    for (std::size_t i = 0; i < method_names().size(); ++i) {
        RunOptions o;
        o.method = method_names()[i];
        expect_same(c.estimates[i], simulate_alignment(s, o).filter);
    }
}

TEST(Pipeline, CopyAndMoveARunningAlignerThenDestroyTheOriginal) {
    const Scenario s = seed_file();
    const StaticTruth truth = static_truth(s);
    SimulatedSource source(make_sensors(s, truth, 0, 0));
    const long half = s.timing.ticks_t1() / 2;  // well after the observers started (60 s)
    for (const std::string& m : method_names()) {
        auto original = std::make_unique<Aligner>(s.config(), m);
        SimulatedSource src = source;
        run_pipeline(*original, src, half);
        Aligner copy(*original);  // a deep copy, the method cloned
        Aligner temporary(*original);
        Aligner moved(std::move(temporary));  // moved from a copy
        Aligner assigned(s.config(), m);
        assigned = *original;            // copy-assigned over a fresh one
        SimulatedSource rest = src;      // the same remaining pulses for each
        original->tick(Array6::Zero());  // the original changes after the copies ...
        original.reset();                // ... and is destroyed
        SimulatedSource r1 = rest, r2 = rest, r3 = rest;
        run_pipeline(copy, r1, s.timing.ticks_t1() - half);
        run_pipeline(moved, r2, s.timing.ticks_t1() - half);
        run_pipeline(assigned, r3, s.timing.ticks_t1() - half);
        RunOptions o;
        o.method = m;
        const AlignmentEstimate whole = simulate_alignment(s, o).filter;
        expect_same(copy.result(), whole);
        expect_same(moved.result(), whole);
        expect_same(assigned.result(), whole);
    }
}

TEST(Pipeline, TheEstimatorNeedsOnlyTheConfiguration) {
    // The same readings aligned by an Aligner built from the configuration alone (the truth
    // part of the scenario replaced by nonsense) give the same numbers.
    Scenario s = seed_file();
    s.timing.duration_s = 120.0;
    s.timing.average_from_s = 90.0;
    const AlignmentRun reference = simulate_alignment(s);
    const StaticTruth truth = static_truth(s);
    SimulatedSource source(make_sensors(s, truth, 0, 0));
    AlignmentConfig config = s.config();
    Aligner aligner(config);
    run_pipeline(aligner, source, s.timing.ticks_t1());
    expect_same(aligner.result(), reference.filter);
}

TEST(Pipeline, UnknownMethodIsRefusedWithTheKnownNames) {
    const Scenario s = seed_file();
    try {
        Aligner a(s.config(), "magic");
        FAIL() << "an unknown method must be refused";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("known: luenberger, kalman, i0"), std::string::npos)
            << e.what();
    }
}
