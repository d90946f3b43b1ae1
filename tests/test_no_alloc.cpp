// The per-tick path allocates nothing: operator new is counted while a whole alignment runs.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "envelope.hpp"
#include "sinsalign/alignment.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace sinsalign;

TEST(NoAllocation, PerTickPathAllocatesNothing) {
    std::mt19937_64 rng(17);
    const Scenario s = sinsalign::testing::envelope_scenario(rng, 0.25, 10.0);
    const StaticTruth truth = static_truth(s);
    SensorSimulator sim(s, truth);
    Aligner aligner(s);
    std::vector<HistoryRow> history;
    aligner.record_history(&history);  // reserves the whole run here, before the loop
    const long before = g_allocations.load();
    const long ticks = s.timing.ticks_t1();
    for (long i = 0; i < ticks; ++i) aligner.tick(sim.next());
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0);
    EXPECT_EQ(static_cast<long>(history.size()), s.timing.ticks_t());
    EXPECT_TRUE(aligner.result().alpha_rad.allFinite());
}
