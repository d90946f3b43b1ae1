// The lock-step Monte Carlo batch (issue 15): up to kMcBatchLanes runs of a campaign through the
// 1 kHz chain at once, one SIMD lane per run. Bit-identical to run_monte_carlo_one: every lane
// does the scalar path's operations (+ − × ÷, floor) on the same operands in the same order, with
// no FMA (the build's -ffp-contract=off; the kernels below are compiled for AVX2 / AVX-512 by
// target_clones, which changes the width of the instructions, never an operation). The
// disturbance's cos/sin recurrence depends on the tick alone and is computed once per batch.
//
// What is shared and why it is exact:
//  * the closed form of SensorSimulator::next, x = Ω t + (A/ω) cos Φ (1 − cos ωt) + (A/ω) sin Φ
//    sin ωt: t, 1 − cos ωt and sin ωt are the same numbers for every run of a campaign;
//  * the pulse count E{x / w} times the nominal weight: the scalar path converts floor(x/w) to
//    int64 and back, the identity for every count below 2^53 (a count that large is undefined
//    behaviour in the scalar path's cast anyway); here floor(x/w) × nominal directly;
//  * the filter (6): the same second-order sections (checked) with the same coefficients.
// The random sensor errors and the sway stay per run (their own streams, scalar code) between
// the closed form and the count.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define SINSALIGN_X86_KERNELS 1
#endif

#include "sinsalign/sim/montecarlo.hpp"

namespace sinsalign {

namespace {

constexpr int kW = kMcBatchLanes;
constexpr int kN = 6 * kW;  // element e = lane · 6 + channel

struct alignas(64) LaneState {
    double rate[kN], amp_cos[kN], amp_sin[kN], weight[kN], nominal[kN];
    double rinv[kN];  // 1 / weight, rounded: the fast count, checked (count_fast)
    double x[kN];     // the true cumulative values of the current tick
    double y[kN];     // the filter (6) output
    double x1[2][kN], x2[2][kN], y1[2][kN], dy1[2][kN];
};

struct Sec {
    double c, e, g;
    int zeros;
};

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SINSALIGN_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SINSALIGN_SIMD_CLONES
#endif

/// in = floor(x / weight) × nominal, the scalar path's count, without a division per element:
/// q' = x · fl(1/w) differs from the scalar's q = fl(x/w) by at most 3u|q'| (u = 2^-53), so
/// when q' lies farther than m = 2^-49 |q'| (16u, with room for the rounding of the test) from
/// every integer, floor(q) = floor(q'). Otherwise (an element within m of an integer: about
/// one in 10^8, or x = 0, or a NaN) the whole tick is redone with the exact division.
inline __attribute__((always_inline)) void count_fast(const double* x, const LaneState& L,
                                                      double* in) {
    int near = 0;
    for (int e = 0; e < kN; ++e) {
        const double q = x[e] * L.rinv[e];
        const double k = std::floor(q);
        const double f = q - k;
        const double m = std::fabs(q) * 0x1p-49 + 0x1p-1000;
        near |= static_cast<int>(!(f > m && f < 1.0 - m));
        in[e] = k * L.nominal[e];
    }
    if (near != 0)
        for (int e = 0; e < kN; ++e) in[e] = std::floor(x[e] / L.weight[e]) * L.nominal[e];
}

/// x = rate·t + amp_cos·(1 − c) + amp_sin·s for every element (SensorSimulator::next's order).
SINSALIGN_SIMD_CLONES void closed_form(LaneState& L, double t, double omc, double s) {
    for (int e = 0; e < kN; ++e) L.x[e] = (L.rate[e] * t + L.amp_cos[e] * omc) + L.amp_sin[e] * s;
}

/// One section of the filter (6) on element e, its numerator N(x) = n given (IirFilter::step's
/// order): the section's state moves on and in[e] becomes its output.
inline __attribute__((always_inline)) void section_step(const Sec& q, double n, double* in,
                                                        double* x1, double* x2, double* y1,
                                                        double* dy1, int e) {
    const double r = (q.g * n - q.c * y1[e]) - q.e * dy1[e];
    const double dy = dy1[e] + r;
    const double y = y1[e] + dy;
    x2[e] = x1[e];
    x1[e] = in[e];
    dy1[e] = dy;
    y1[e] = y;
    in[e] = y;
}

/// The filter (6), section by section, on every element of `in`, which becomes its output.
inline __attribute__((always_inline)) void filter_sections(LaneState& L, const Sec* sec, int nsec,
                                                           double* in) {
    for (int k = 0; k < nsec; ++k) {
        const Sec q = sec[k];
        double* x1 = L.x1[k];
        double* x2 = L.x2[k];
        double* y1 = L.y1[k];
        double* dy1 = L.dy1[k];
        if (q.zeros == 2) {
            for (int e = 0; e < kN; ++e)
                section_step(q, (in[e] + x2[e]) + 2.0 * x1[e], in, x1, x2, y1, dy1, e);
        } else {
            for (int e = 0; e < kN; ++e)
                section_step(q, q.zeros == 1 ? in[e] + x1[e] : in[e], in, x1, x2, y1, dy1, e);
        }
    }
}

/// The counts × nominal weights, then the filter (6) (IirFilter::step's order).
SINSALIGN_SIMD_CLONES void count_and_filter(LaneState& L, const Sec* sec, int nsec) {
    double in[kN];
    count_fast(L.x, L, in);
    filter_sections(L, sec, nsec, in);
    for (int e = 0; e < kN; ++e) L.y[e] = in[e];
}

/// Both for `count` ticks whose shared t, 1 − cos ωt, sin ωt are given (no per-run part).
SINSALIGN_SIMD_CLONES void ticks_block(LaneState& L, const Sec* sec, int nsec, const double* t,
                                       const double* omc, const double* s, int count) {
    double in[kN];
    for (int j = 0; j < count; ++j) {
        double x[kN];
        for (int e = 0; e < kN; ++e)
            x[e] = (L.rate[e] * t[j] + L.amp_cos[e] * omc[j]) + L.amp_sin[e] * s[j];
        count_fast(x, L, in);
        filter_sections(L, sec, nsec, in);
    }
    for (int e = 0; e < kN; ++e) L.y[e] = in[e];
}

#ifdef SINSALIGN_X86_KERNELS
/// The kernels' count of 4 elements, floor(x / w) × nominal by the checked reciprocal
/// (count_fast's test; the exact division when an element is near an integer).
__attribute__((target("avx2"), always_inline)) inline __m256d count_avx2(__m256d x, __m256d rinv,
                                                                         __m256d nom,
                                                                         const double* weight) {
    const __m256d one = _mm256_set1_pd(1.0), sign = _mm256_set1_pd(-0.0);
    const __m256d scale = _mm256_set1_pd(0x1p-49), tiny = _mm256_set1_pd(0x1p-1000);
    const __m256d q = _mm256_mul_pd(x, rinv);
    __m256d k = _mm256_floor_pd(q);
    const __m256d f = _mm256_sub_pd(q, k);
    const __m256d m = _mm256_add_pd(_mm256_mul_pd(_mm256_andnot_pd(sign, q), scale), tiny);
    const __m256d ok = _mm256_and_pd(_mm256_cmp_pd(f, m, _CMP_GT_OQ),
                                     _mm256_cmp_pd(f, _mm256_sub_pd(one, m), _CMP_LT_OQ));
    if (_mm256_movemask_pd(ok) != 0xF)
        k = _mm256_floor_pd(_mm256_div_pd(x, _mm256_load_pd(weight)));
    return _mm256_mul_pd(k, nom);
}

/// One section of the filter (6) on 4 elements held in registers (IirFilter::step's order, as
/// section_step): its state moves on; returns its output.
__attribute__((target("avx2"), always_inline)) inline __m256d section_avx2(__m256d in, int zeros,
                                                                           __m256d g, __m256d c,
                                                                           __m256d e, __m256d& x1,
                                                                           __m256d& x2, __m256d& y1,
                                                                           __m256d& dy1) {
    __m256d n = in;  // N(x) of the section's zeros
    if (zeros == 2)
        n = _mm256_add_pd(_mm256_add_pd(in, x2), _mm256_mul_pd(_mm256_set1_pd(2.0), x1));
    else if (zeros == 1)
        n = _mm256_add_pd(in, x1);
    const __m256d r = _mm256_sub_pd(_mm256_sub_pd(_mm256_mul_pd(g, n), _mm256_mul_pd(c, y1)),
                                    _mm256_mul_pd(e, dy1));
    const __m256d dy = _mm256_add_pd(dy1, r);
    const __m256d y = _mm256_add_pd(y1, dy);
    x2 = x1;
    x1 = in;
    dy1 = dy;
    y1 = y;
    return y;
}
#endif

#ifdef SINSALIGN_X86_KERNELS
#define SINSALIGN_KERNEL_NAME ticks_block_avx2
#define SINSALIGN_KERNEL_TARGET "avx2"
#include "montecarlo_batch_kernel.inc"
#undef SINSALIGN_KERNEL_NAME
#undef SINSALIGN_KERNEL_TARGET
#define SINSALIGN_KERNEL_NAME ticks_block_avx512vl
#define SINSALIGN_KERNEL_TARGET "avx2,avx512f,avx512vl"
#include "montecarlo_batch_kernel.inc"
#undef SINSALIGN_KERNEL_NAME
#undef SINSALIGN_KERNEL_TARGET
#endif

using TicksBlock = void (*)(LaneState&, const Sec*, int, const double*, const double*,
                            const double*, int);

/// The kernel for this machine: AVX2 intrinsics (with 32 registers under AVX-512VL) for a filter
/// (6) of one or two sections, else the portable loops.
TicksBlock pick_kernel(const Sec* sec, int nsec) {
    (void)sec;
    if (nsec < 1 || nsec > 2) return ticks_block;
#ifdef SINSALIGN_X86_KERNELS
    if (__builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx2"))
        return ticks_block_avx512vl;
    if (__builtin_cpu_supports("avx2")) return ticks_block_avx2;
#endif
    return ticks_block;
}

}  // namespace

/// Reads the simulators' constants (a friend of SensorSimulator).
class SensorLanes {
  public:
    static bool same_clock(const SensorSimulator& a, const SensorSimulator& b) {
        return a.t1_s_ == b.t1_s_ && a.f_t1_ == b.f_t1_ && a.cos_step_ == b.cos_step_ &&
               a.sin_step_ == b.sin_step_ && a.resync_every_ == b.resync_every_ && a.n_ == 0 &&
               b.n_ == 0 && a.c_ == b.c_ && a.s_ == b.s_;
    }
    static void load(const SensorSimulator& sim, LaneState& L, int lane) {
        for (int i = 0; i < 6; ++i) {
            const int e = lane * 6 + i;
            L.rate[e] = sim.rate_[i];
            L.amp_cos[e] = sim.amp_cos_[i];
            L.amp_sin[e] = sim.amp_sin_[i];
            L.weight[e] = sim.weight_[i];
            L.nominal[e] = sim.nominal_[i];
            L.rinv[e] = 1.0 / sim.weight_[i];
        }
    }
    static bool has_per_run_part(const SensorSimulator& sim) {
        return sim.noise_.has_value() || sim.sway_.has_value();
    }
    /// The per-run part of next() after the closed form: sway, then the random errors.
    static void per_run(SensorSimulator& sim, double* lane_x) {
        Array6 v = Eigen::Map<const Array6>(lane_x);
        if (sim.sway_) v += sim.sway_->next();
        if (sim.noise_) sim.noise_->add(v);
        Eigen::Map<Array6> out(lane_x);
        out = v;
    }
    static double t1(const SensorSimulator& sim) { return sim.t1_s_; }
    static double f_t1(const SensorSimulator& sim) { return sim.f_t1_; }
    static double cos_step(const SensorSimulator& sim) { return sim.cos_step_; }
    static double sin_step(const SensorSimulator& sim) { return sim.sin_step_; }
    static int resync(const SensorSimulator& sim) { return sim.resync_every_; }
};

namespace {

struct LaneRun {
    McRun run;
    Scenario s;
    AlignmentRun alignment;
    std::optional<SensorSimulator> sim;
    std::optional<Aligner> aligner;
};

bool same_sections(const detail::Sections& a, const detail::Sections& b) {
    if (a.count != b.count) return false;
    for (int i = 0; i < a.count; ++i) {
        const auto& p = a.s[static_cast<std::size_t>(i)];
        const auto& q = b.s[static_cast<std::size_t>(i)];
        if (p.c != q.c || p.e != q.e || p.g != q.g || p.zeros != q.zeros) return false;
    }
    return true;
}

}  // namespace

namespace {

/// The lanes of runs idx[0 .. lanes): as run_monte_carlo_one, the dispersed values first, then
/// the sensors' streams; as simulate_alignment, the static run, the sensors and the aligner.
/// True when they can run in lock-step (prefiltered readings, the same ticks, clock and T1
/// filter as lane 0).
bool prepare_lanes(std::vector<LaneRun>& lr, const Scenario& nominal, std::uint64_t seed,
                   const long* idx, const RunOptions& options) {
    bool lockstep = !options.keep_history;
    for (std::size_t l = 0; l < lr.size(); ++l) {
        LaneRun& x = lr[l];
        x.run.index = idx[l];
        x.run.stream_seed = run_stream_seed(seed, static_cast<std::uint64_t>(idx[l]));
        Rng rng(x.run.stream_seed);
        x.run.values = sample_dispersion(nominal, rng);
        x.s = apply_dispersion(nominal, x.run.values, seed, idx[l]);
        x.alignment = static_run(x.s);
        x.sim.emplace(make_sensors(x.s, x.alignment.truth, seed, idx[l]));
        x.aligner.emplace(x.s.config(), options.method);
        lockstep = lockstep && x.aligner->accepts_prefiltered() &&
                   x.s.timing.ticks_t1() == lr[0].s.timing.ticks_t1() &&
                   x.s.timing.ratio() == lr[0].s.timing.ratio() &&
                   SensorLanes::same_clock(*x.sim, *lr[0].sim) &&
                   same_sections(detail::make_sections(x.aligner->filters().t1),
                                 detail::make_sections(lr[0].aligner->filters().t1));
    }
    return lockstep;
}

/// The lanes' constants into L (unused lanes repeat lane 0: their numbers are computed and never
/// read), the T1 filter's sections into sec and IirFilter's initial state, reset(0); returns
/// the number of sections.
int load_lanes(LaneState& L, const std::vector<LaneRun>& lr, Sec* sec) {
    const int lanes = static_cast<int>(lr.size());
    for (int l = 0; l < kW; ++l)
        SensorLanes::load(*lr[static_cast<std::size_t>(l < lanes ? l : 0)].sim, L, l);
    const detail::Sections secs = detail::make_sections(lr[0].aligner->filters().t1);
    for (int k = 0; k < secs.count; ++k) {
        const auto& q = secs.s[static_cast<std::size_t>(k)];
        sec[k] = Sec{q.c, q.e, q.g, q.zeros};
    }
    for (int k = 0; k < 2; ++k)
        for (int e = 0; e < kN; ++e) L.x1[k][e] = L.x2[k][e] = L.y1[k][e] = L.dy1[k][e] = 0.0;
    return secs.count;
}

/// The disturbance's clock shared by every lane: SensorSimulator::next's cos/sin recurrence,
/// resynchronised every `resync` ticks.
struct LaneClock {
    double t1, f_t1, cs, ss;
    int resync;
    int resync_in = resync;  // n % resync == 0 at the re-synchronisations
    long n = 0;
    double c = 1.0, s = 0.0;

    explicit LaneClock(const SensorSimulator& sim)
        : t1(SensorLanes::t1(sim)),
          f_t1(SensorLanes::f_t1(sim)),
          cs(SensorLanes::cos_step(sim)),
          ss(SensorLanes::sin_step(sim)),
          resync(SensorLanes::resync(sim)) {}

    /// The next `block` ticks' t, 1 − cos ωt and sin ωt.
    void advance(int block, double* tb, double* ob, double* sb) {
        for (int j = 0; j < block; ++j) {
            ++n;
            advance_cos_sin(c, s, cs, ss, resync_in, resync, f_t1, n);
            tb[j] = static_cast<double>(n) * t1;
            ob[j] = 1.0 - c;
            sb[j] = s;
        }
    }
};

/// The lanes' 1 kHz chain in lock-step, T step by T step up to the last one (ticks after it
/// change nothing in the result), each aligner fed its lane of the filter's output.
void run_lockstep(std::vector<LaneRun>& lr) {
    static thread_local LaneState L;
    const int lanes = static_cast<int>(lr.size());
    Sec sec[2]{};
    const int nsec = load_lanes(L, lr, sec);
    const TicksBlock kernel = pick_kernel(sec, nsec);
    bool per_run = false;
    for (const LaneRun& x : lr) per_run = per_run || SensorLanes::has_per_run_part(*x.sim);
    LaneClock clock(*lr[0].sim);
    const int ratio = lr[0].s.timing.ratio();
    const long last = lr[0].s.timing.ticks_t1() / ratio * ratio;
    std::vector<double> tb(static_cast<std::size_t>(ratio)), ob(tb.size()), sb(tb.size());
    while (clock.n < last) {
        const int block = static_cast<int>(std::min<long>(ratio - clock.n % ratio, last - clock.n));
        clock.advance(block, tb.data(), ob.data(), sb.data());
        if (!per_run) {
            kernel(L, sec, nsec, tb.data(), ob.data(), sb.data(), block);
        } else {
            for (int j = 0; j < block; ++j) {
                closed_form(L, tb[static_cast<std::size_t>(j)], ob[static_cast<std::size_t>(j)],
                            sb[static_cast<std::size_t>(j)]);
                for (int l = 0; l < lanes; ++l)
                    SensorLanes::per_run(*lr[static_cast<std::size_t>(l)].sim, &L.x[l * 6]);
                count_and_filter(L, sec, nsec);
            }
        }
        for (int l = 0; l < lanes; ++l) {
            const Array6 y = Eigen::Map<const Array6>(&L.y[l * 6]);
            lr[static_cast<std::size_t>(l)].aligner->tick_prefiltered(y, block);
        }
    }
}

}  // namespace

std::vector<McRun> run_monte_carlo_batch(const Scenario& nominal, std::uint64_t seed,
                                         const std::vector<long>& indices,
                                         const RunOptions& options) {
    std::vector<McRun> out;
    out.reserve(indices.size());
    for (std::size_t from = 0; from < indices.size(); from += kW) {
        const std::size_t lanes = std::min<std::size_t>(kW, indices.size() - from);
        std::vector<LaneRun> lr(lanes);
        if (!prepare_lanes(lr, nominal, seed, indices.data() + from, options)) {
            for (std::size_t l = 0; l < lanes; ++l) {  // the scalar path, run by run
                RunOptions o = options;
                o.keep_history = false;
                out.push_back(run_monte_carlo_one(nominal, seed, indices[from + l], o));
            }
            continue;
        }
        run_lockstep(lr);
        for (LaneRun& x : lr) {
            const AlignmentEstimate f = x.aligner->result();
            x.run.filter = filter_errors(f, x.alignment.truth, x.s.alpha0_rad);
            x.run.analytic =
                analytic_errors(x.alignment.analytic, x.alignment.truth, x.s.alpha0_rad);
            x.run.has_covariance = f.has_covariance;
            x.run.covariance = f.covariance;
            out.push_back(x.run);
        }
    }
    return out;
}

}  // namespace sinsalign
