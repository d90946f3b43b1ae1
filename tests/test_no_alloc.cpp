// The per-tick path allocates nothing: operator new is counted while a whole alignment runs.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "envelope.hpp"
#include "sinsalign/sim/simulation.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

// Every replaceable form is replaced, so that each allocation and its deallocation go through
// the same pair (malloc/free): replacing only some forms mixes this malloc with the library's
// own new (std::stable_sort's nothrow buffer), which AddressSanitizer reports as
// alloc-dealloc-mismatch.
namespace {
void* counted_alloc(std::size_t n) noexcept {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    return std::malloc(n == 0 ? 1 : n);
}
void* counted_alloc(std::size_t n, std::align_val_t a) noexcept {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    const std::size_t align =
        static_cast<std::size_t>(a) < sizeof(void*) ? sizeof(void*) : static_cast<std::size_t>(a);
    void* p = nullptr;
    return ::posix_memalign(&p, align, n == 0 ? 1 : n) == 0 ? p : nullptr;
}
}  // namespace

void* operator new(std::size_t n) {
    if (void* p = counted_alloc(n)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
    if (void* p = counted_alloc(n)) return p;
    throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) {
    if (void* p = counted_alloc(n, a)) return p;
    throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
    if (void* p = counted_alloc(n, a)) return p;
    throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
    return counted_alloc(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
    return counted_alloc(n, a);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

using namespace sinsalign;

TEST(NoAllocation, PerTickPathAllocatesNothing) {
    Rng rng(17);
    const Scenario s = sinsalign::testing::envelope_scenario(rng, 0.25, 10.0);
    const StaticTruth truth = static_truth(s);
    SimulatedSource source(SensorSimulator(s, s, truth));
    Aligner aligner(s);
    aligner.keep_history();  // reserves the whole run here, before the loop
    const long before = g_allocations.load();
    const long ticks = s.timing.ticks_t1();
    EXPECT_EQ(run_pipeline(aligner, source, ticks), ticks);
    const long after = g_allocations.load();
    EXPECT_EQ(after - before, 0);
    EXPECT_EQ(static_cast<long>(aligner.history().size()), s.timing.ticks_t());
    EXPECT_TRUE(aligner.result().alpha_rad.allFinite());
}

// i0kf (issue 19): its T1 strapdown, the filter steps, the vertical channel's start and the
// final solve allocate nothing either (a swaying body, so every branch runs).
TEST(NoAllocation, I0KfAllocatesNothing) {
    Scenario s = sinsalign::testing::seed_scenario();
    s.timing.duration_s = 60.0;
    s.timing.average_from_s = 45.0;
    s.sway.amplitude_rad = Vec3::Constant(3e-4);
    s.sway.frequency_hz = 1.5;
    s.sway.lever_arm_m = Vec3(1.0, 2.0, 0.5);
    const StaticTruth truth = static_truth(s);
    SensorSimulator sim(s, s, truth);
    sim.add_sway(s.sway, s.site(), truth.q_0_1, 7);
    SimulatedSource source(std::move(sim));
    Aligner aligner(s, "i0kf");
    const long before = g_allocations.load();
    const long ticks = s.timing.ticks_t1();
    EXPECT_EQ(run_pipeline(aligner, source, ticks), ticks);
    const MethodEstimate e = aligner.method().estimate();
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_TRUE(e.alpha_rad.allFinite());
}

#include "io/scenario_toml.hpp"
#include "sinsalign/sim/flight.hpp"

TEST(NoAllocation, FlightPerTickPathAllocatesNothing) {
    const Scenario s =
        io::load_scenario(std::string(SINSALIGN_SOURCE_DIR) + "/scenarios/seed_flight.toml");
    const Site site = s.site();
    const GravityModel g(site);
    const Quat q0 = body_turn(s.alpha0_rad);
    FlightTruth truth(g, s.flight, q0, site.velocity_0, s.timing.sample_period_s);
    SensorSimulator sensors = make_flight_sensors(s, truth);
    ReadingCompensator comp(sensors.nominal_weights(), Vec3::Zero(), s.timing.sample_period_s);
    NavState x0;
    x0.q_i_1 = q0;
    x0.v_i = site.velocity_0;
    Strapdown nav(g, x0, s.timing.sample_period_s);
    Vec3 dth, dv;
    const long before = g_allocations.load();
    for (long i = 0; i < 60000; ++i) {
        comp.increments(sensors.next(), dth, dv);
        nav.step(dth, dv);
        truth.step();
    }
    EXPECT_EQ(g_allocations.load() - before, 0);
    EXPECT_TRUE(nav.state().v_i.allFinite());
}
