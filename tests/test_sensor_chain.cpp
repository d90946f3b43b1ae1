// The time-domain sensor chain (issue 3): closed-form integration, pulses, and the 20 Hz outputs
// averaging to the static model.
#include <gtest/gtest.h>

#include <cstring>

#include "envelope.hpp"
#include "sinsalign/core/units.hpp"
#include "sinsalign/sim/sensor_sim.hpp"
#include "sinsalign/sim/simulation.hpp"
#include "test_helpers.hpp"

using namespace sinsalign;
using namespace sinsalign::units;

TEST(SensorChain, ClosedFormIntegrationMatchesQuadrature) {
    Rng rng(3);
    for (int k = 0; k < 10; ++k) {
        const Scenario s = sinsalign::testing::envelope_scenario(rng, 0.25, 50.0);
        const StaticTruth truth = static_truth(s);
        SensorSimulator sim(s, s, truth);
        const double w = 2.0 * kPi * s.disturbance_frequency_hz;
        Array6 rate0, amp;
        for (int i = 0; i < 3; ++i) {
            rate0[i] = truth.omega_1s[i];
            rate0[3 + i] = truth.a_1s[i];
            amp[i] = s.gyro.disturbance[i];
            amp[3 + i] = s.accel.disturbance[i];
        }
        // composite Simpson on [0, t] with 20000 panels of the rate (3)
        const double t = 1.234;
        const int n = 20000;
        Array6 sum = Array6::Zero();
        for (int j = 0; j <= n; ++j) {
            const double tj = t * j / n;
            const double wgt = (j == 0 || j == n) ? 1.0 : (j % 2 == 1 ? 4.0 : 2.0);
            for (int i = 0; i < 6; ++i)
                sum[i] +=
                    wgt * (rate0[i] + amp[i] * std::sin(w * tj + s.disturbance_phase_rad[i % 3]));
        }
        const Array6 quad = sum * (t / n / 3.0);
        const Array6 closed = sim.true_cumulative_at(t);
        for (int i = 0; i < 6; ++i)
            EXPECT_NEAR(closed[i], quad[i], 1e-9 * (1.0 + std::abs(quad[i])));
        // the per-tick recurrence agrees with the closed form
        for (int j = 0; j < 1234; ++j) sim.next();
        const Array6 at = sim.true_cumulative_at(1.234);
        for (int i = 0; i < 6; ++i)
            EXPECT_NEAR(sim.true_cumulative()[i], at[i], 1e-12 * (1.0 + std::abs(at[i])));
    }
}

TEST(SensorChain, QuantizationErrorStaysBelowOnePulse) {
    Rng rng(4);
    Scenario s = sinsalign::testing::envelope_scenario(rng, 0.25, 500.0);
    const StaticTruth truth = static_truth(s);
    SensorSimulator sim(s, s, truth);
    Array6 weight;
    for (int i = 0; i < 3; ++i) {
        weight[i] = (1.0 + s.gyro.scale_error[i]) * s.pulses.gyro_rad;
        weight[3 + i] = (1.0 + s.accel.scale_error[i]) * s.pulses.accel_mps;
    }
    double worst = 0.0;
    for (long j = 0; j < 600000; ++j) {
        const PulseCounts& c = sim.next();
        for (int i = 0; i < 6; ++i) {
            const double e = sim.true_cumulative()[i] / weight[i] -
                             static_cast<double>(c[static_cast<size_t>(i)]);
            ASSERT_GE(e, 0.0);
            ASSERT_LT(e, 1.0);
            worst = std::max(worst, e);
        }
    }
    EXPECT_GT(worst, 0.9);  // the bound is reached, not trivially satisfied
}

TEST(SensorChain, FilteredOutputsAverageToTheStaticModel) {
    // Issue 3: over the averaging window the (9) outputs average to a_1^c, Ω_1^c within 1e-5 m/s²
    // and 0.001 °/h for disturbances in 3.7-480 Hz anywhere in the envelope.
    Rng rng(6);
    for (int k = 0; k < 12; ++k) {
        Scenario s = sinsalign::testing::envelope_scenario(rng, 3.7, 480.0);
        for (int i = 0; i < 3; ++i) {  // the seed's amplitudes
            s.accel.disturbance[i] = 2.934;
            s.gyro.disturbance[i] = degph_to_radps(4.512);
        }
        const AlignmentRun r = simulate_alignment(s, sinsalign::testing::with_history());
        const std::vector<HistoryRow>& h = r.history;
        Array6 mean = Array6::Zero();
        long n = 0;
        for (const HistoryRow& row : h)
            if (row.t_s > s.timing.average_from_s + 1e-9) {
                mean += row.rate;
                ++n;
            }
        mean /= static_cast<double>(n);
        for (int i = 0; i < 3; ++i) {
            EXPECT_NEAR(mean[3 + i], r.truth.a_1c[i], 1e-5) << "f = " << s.disturbance_frequency_hz;
            EXPECT_NEAR(radps_to_degph(mean[i]), radps_to_degph(r.truth.omega_1c[i]), 0.001)
                << "f = " << s.disturbance_frequency_hz;
        }
    }
}

TEST(SensorChain, SameInputsSameBits) {
    Rng rng(8);
    const Scenario s = sinsalign::testing::envelope_scenario(rng);
    const std::vector<HistoryRow> a =
        simulate_alignment(s, sinsalign::testing::with_history()).history;
    const std::vector<HistoryRow> b =
        simulate_alignment(s, sinsalign::testing::with_history()).history;
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i)
        ASSERT_EQ(0, std::memcmp(a[i].rate.data(), b[i].rate.data(), sizeof(double) * 6));
}
