// The fit of the noise terms to an Allan curve (allan.hpp; the rules and their figures:
// docs/noise.md). Weighted non-negative least squares in (Q², N², σ², K²) on a grid of the
// Gauss-Markov correlation time, reweighted from the model, the model chosen by Mallows' Cp.
#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sinsalign/estimator/allan.hpp"

namespace sinsalign {

namespace {

enum Term { kQ = 0, kN = 1, kGM = 2, kK = 3 };
constexpr int kTerms = 4;
constexpr double kPeakOfGm = 1.893;  // T of the GM's ADEV peak over τc
constexpr int kTauGrid = 41;
constexpr std::size_t kNeighbourhood = 4;  ///< τc grid steps searched after a reweighting

struct Points {
    Eigen::ArrayXd tau, avar, rel;  ///< rel: relative σ of AVAR, √(2/EDF)
};

struct TermFit {
    std::array<double, kTerms> coef{};  ///< Q², N², σ², K²
    std::array<double, kTerms> var{};   ///< their formal variances
    std::array<double, kTerms> max_share{};
    double tau_c = 0.0, chi2 = 0.0;
    int params = 0;
};

Eigen::ArrayXd column(int term, const Eigen::ArrayXd& tau, double tau_c) {
    switch (term) {
        case kQ:
            return 3.0 / tau.square();
        case kN:
            return 1.0 / tau;
        case kGM: {
            Eigen::ArrayXd g(tau.size());
            for (Eigen::Index i = 0; i < tau.size(); ++i)
                g[i] = tau_c > 0 ? gauss_markov_avar(tau[i], tau_c) : 0.0;
            return g;
        }
        default:
            return tau / 3.0;
    }
}

std::vector<double> tau_c_grid(const Points& p) {
    std::vector<double> grid{0.0};
    const double lo = 10.0 * p.tau[0], hi = p.tau[p.tau.size() - 1] / (2.0 * kPeakOfGm);
    if (hi <= lo) return grid;
    for (int i = 0; i < kTauGrid; ++i)
        grid.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (kTauGrid - 1)));
    return grid;
}

/// The τc grid of a set of points and the Gauss-Markov column at each τc of it (column 0: τc = 0,
/// a zero column).
struct GmTable {
    std::vector<double> grid;
    Eigen::ArrayXXd gm;                        ///< column gi: the GM column at τc = grid[gi]
    std::array<Eigen::ArrayXd, kTerms> fixed;  ///< the columns of Q, N, K (kGM unused)
    bool ready = false;
};

// The GmTable of points first ... last − 1 of a curve, kept for the curve last fitted on this
// thread: the six channels of a record have the same T and their start searches (rule 5) go
// through the same sets of points, so each set's exponentials are computed once, not per channel.
// Bounded: one curve's starts. The same values as computed afresh.
const GmTable& gm_table(const AllanCurve& c, std::size_t first, std::size_t last, const Points& p) {
    struct Cache {
        std::vector<double> tau;
        std::size_t last = 0;
        std::vector<GmTable> by_first;
    };
    thread_local Cache cache;
    if (cache.last != last || cache.tau != c.tau_s) {
        cache.tau = c.tau_s;
        cache.last = last;
        cache.by_first.assign(last, GmTable{});
    }
    GmTable& t = cache.by_first[first];
    if (!t.ready) {
        t.grid = tau_c_grid(p);
        t.gm.resize(p.tau.size(), static_cast<Eigen::Index>(t.grid.size()));
        for (std::size_t gi = 0; gi < t.grid.size(); ++gi)
            t.gm.col(static_cast<Eigen::Index>(gi)) = column(kGM, p.tau, t.grid[gi]);
        for (int k : {kQ, kN, kK}) t.fixed[k] = column(k, p.tau, 0.0);
        t.ready = true;
    }
    return t;
}

/// The columns of every term on the points: Q, N, K, and the Gauss-Markov column at every τc of
/// the grid (GmTable).
struct Design {
    const Points& p;
    const std::vector<double>& grid;
    const std::array<Eigen::ArrayXd, kTerms>& fixed;  ///< kGM unused
    const Eigen::ArrayXXd& gm;
    Design(const Points& pts, const GmTable& t) : p(pts), grid(t.grid), fixed(t.fixed), gm(t.gm) {}
    Eigen::Ref<const Eigen::ArrayXd> col(int term, std::size_t grid_index) const {
        if (term == kGM) return gm.col(static_cast<Eigen::Index>(grid_index));
        return fixed[term];
    }
};

using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kTerms, kTerms>;
using Coef = std::array<double, kTerms>;  ///< one value per Term, 0 for a term not in the model
constexpr int kGmBit = 1 << kGM;
constexpr int kMaxGrid = kTauGrid + 1;

// Cholesky factorization and solve of the m × m system a x = b (the lower triangle of a read,
// the factor left there), with the operations of Eigen::LLT (llt_inplace::unblocked and its two
// triangular solves) in their order, so that x has the same bits as LLT::solve gives; false when
// a is not positive definite. m a template argument: the loops unrolled.
template <int m>
bool llt_solve(double (&a)[kTerms][kTerms], double (&b)[kTerms]) {
    for (int k = 0; k < m; ++k) {
        double x = a[k][k];
        if (k > 0) {
            double s = a[k][0] * a[k][0];
            for (int j = 1; j < k; ++j) s = s + a[k][j] * a[k][j];
            x -= s;
        }
        if (x <= 0.0) return false;
        a[k][k] = x = std::sqrt(x);
        for (int i = k + 1; i < m; ++i) {
            if (k > 0) {
                double s = a[i][0] * a[k][0];
                for (int j = 1; j < k; ++j) s = s + a[i][j] * a[k][j];
                a[i][k] -= s;
            }
            a[i][k] /= x;
        }
    }
    for (int i = 0; i < m; ++i)  // L y = b, column by column
        if (b[i] != 0.0) {
            b[i] /= a[i][i];
            for (int s = i + 1; s < m; ++s) b[s] -= b[i] * a[s][i];
        }
    for (int i = m - 1; i >= 0; --i) {  // Lᵀ x = y, row by row
        if (i + 1 < m) {
            double t = a[i + 1][i] * b[i + 1];
            for (int j = i + 2; j < m; ++j) t = t + a[j][i] * b[j];
            b[i] -= t;
        }
        if (b[i] != 0.0) b[i] /= a[i][i];
    }
    return true;
}

// hᵀx with the bits of Eigen's dot of two short dynamic vectors (two SSE2 packets for m = 4).
template <int m>
double short_dot(const double (&h)[kTerms], const double (&x)[kTerms]) {
    if constexpr (m == 4) return (h[0] * x[0] + h[2] * x[2]) + (h[1] * x[1] + h[3] * x[3]);
    double s = h[0] * x[0];
    for (int j = 1; j < m; ++j) s = s + h[j] * x[j];
    return s;
}

// The solution x (and the dot hᵀx) of the m × m system: false when not positive definite.
template <int m>
bool solve_and_dot(double (&a)[kTerms][kTerms], double (&x)[kTerms], const double (&h)[kTerms],
                   double& dot) {
    if (!llt_solve<m>(a, x)) return false;
    dot = short_dot<m>(h, x);
    return true;
}

/// The least-squares solution on one subset of the terms.
struct SubsetSolution {
    bool solved;    ///< positive definite, finite: r is its residual
    bool positive;  ///< and every coefficient > 0: x is the solution
    double r;       ///< bᵀWb − hᵀx, at least 0
    Coef x;         ///< unscaled, 0 outside the subset
};

/// Scaled normal equations of some of the terms and the solutions of subsets of them.
struct Cell {
    int have = 0;      ///< set: the fixed cell's computed; a GM cell's the weights' generation
    int sol_have = 0;  ///< bit `mask`: the solution of subset `mask` is in sol[mask]
    double g[kTerms][kTerms], h[kTerms], scale[kTerms];
    double raw_gm[kTerms];  ///< a GM cell's unscaled products of the GM column with Q, N, K
    SubsetSolution sol[16];
};

// The least-squares solution of subset `mask` of the cell's terms; m and the columns known at
// compile time.
template <int mask>
void solve_subset(const Cell& c, double bb, SubsetSolution& s) {
    constexpr int m = std::popcount(static_cast<unsigned>(mask));
    constexpr std::array<int, kTerms> cols = [] {
        std::array<int, kTerms> k{};
        int n = 0;
        for (int j = 0; j < kTerms; ++j)
            if (mask & (1 << j)) k[static_cast<std::size_t>(n++)] = j;
        return k;
    }();
    double a[kTerms][kTerms], x[kTerms], h[kTerms];
    for (int i = 0; i < m; ++i) {
        x[i] = h[i] = c.h[cols[i]];
        for (int j = 0; j <= i; ++j) a[i][j] = c.g[cols[i]][cols[j]];
    }
    s.solved = s.positive = false;
    if (!llt_solve<m>(a, x)) return;  // a zero or dependent column
    bool positive = true;
    for (int i = 0; i < m; ++i) {
        if (!std::isfinite(x[i])) return;
        positive = positive && x[i] > 0.0;
    }
    s.solved = true;
    s.r = std::max(bb - short_dot<m>(h, x), 0.0);
    if (!positive) return;
    s.positive = true;
    s.x = Coef{};
    for (int i = 0; i < m; ++i) s.x[cols[i]] = x[i] / c.scale[cols[i]];
}

using SolveSubset = void (*)(const Cell&, double, SubsetSolution&);
constexpr std::array<SolveSubset, 16> kSolveSubset = {
    nullptr,          solve_subset<1>,  solve_subset<2>,  solve_subset<3>,
    solve_subset<4>,  solve_subset<5>,  solve_subset<6>,  solve_subset<7>,
    solve_subset<8>,  solve_subset<9>,  solve_subset<10>, solve_subset<11>,
    solve_subset<12>, solve_subset<13>, solve_subset<14>, solve_subset<15>};

// k sums Σ_i x_i at once, x_i given two at a time by packet(i) (indices i, i + 1) and one at a
// time by scalar(i), each added up as Eigen's sum() adds up a dynamic-size expression (SSE2
// packets, the alignment start 0 of an expression): two packet accumulators over blocks of four,
// added together, then the last pair, the two lanes, the odd last one. The same bits as k calls
// of (…).sum(), one pass.
#if defined(__SSE2__)
template <std::size_t k>
struct Packets {
    __m128d v[k];
};

template <std::size_t k, class Packet, class Scalar>
std::array<double, k> fused_sums(Eigen::Index n, Packet packet, Scalar scalar) {
    std::array<double, k> res{};
    if (n == 0) return res;
    if (n == 1) return scalar(0);
    const Eigen::Index n2 = n / 2 * 2, n4 = n / 4 * 4;
    Packets<k> p0 = packet(0);
    if (n2 > 2) {
        Packets<k> p1 = packet(2);
        for (Eigen::Index i = 4; i < n4; i += 4) {
            const Packets<k> a = packet(i), b = packet(i + 2);
            for (std::size_t j = 0; j < k; ++j) {
                p0.v[j] = _mm_add_pd(p0.v[j], a.v[j]);
                p1.v[j] = _mm_add_pd(p1.v[j], b.v[j]);
            }
        }
        for (std::size_t j = 0; j < k; ++j) p0.v[j] = _mm_add_pd(p0.v[j], p1.v[j]);
        if (n2 > n4) {
            const Packets<k> a = packet(n4);
            for (std::size_t j = 0; j < k; ++j) p0.v[j] = _mm_add_pd(p0.v[j], a.v[j]);
        }
    }
    for (std::size_t j = 0; j < k; ++j)
        res[j] = _mm_cvtsd_f64(_mm_add_sd(p0.v[j], _mm_unpackhi_pd(p0.v[j], p0.v[j])));
    if (n2 < n) {
        const std::array<double, k> x = scalar(n - 1);
        for (std::size_t j = 0; j < k; ++j) res[j] = res[j] + x[j];
    }
    return res;
}
#endif

/// The weighted normal equations of the four terms under one weighting, their columns scaled to
/// unit norm: G = DᵀAᵀWAD, h = DᵀAᵀWb, bb = bᵀWb (W = 1/σ², D = the columns' inverse norms).
/// A model's are the principal submatrix of its terms, a subset's that of the subset. Each entry
/// is computed when first needed, those of Q, N and K once, those with the GM column once per τc
/// of the grid; the subsets' least-squares solutions likewise, once each.
class WeightedNormal {
  public:
    explicit WeightedNormal(const Design& d) : d_(d) {}

    /// Under the weights w (kept by reference): nothing computed yet.
    void reset(const Eigen::ArrayXd& w) {
        w_ = &w;
        bb_ = ((w * d_.p.avar) * d_.p.avar).sum();
        fixed_.have = fixed_.sol_have = 0;
        ++generation_;  // every GM cell stale
    }

    double bb() const { return bb_; }

    /// The entries among the terms of `mask` at τc = grid[gi] computed.
    /// (Every model has Q and N: all of Q, N, K at once; with the GM column, all four.)
    void prepare(int mask, std::size_t gi) {
        if (!fixed_.have) prepare_fixed();
        if ((mask & kGmBit) && cells_[gi].have != generation_) prepare_gm(cells_[gi], gi);
    }

    /// The unconstrained least squares on the terms of `mask` (prepared at gi).
    const SubsetSolution& solution(int mask, std::size_t gi) {
        Cell& c = (mask & kGmBit) ? cells_[gi] : fixed_;
        if (!(c.sol_have & (1 << mask))) {
            kSolveSubset[static_cast<std::size_t>(mask)](c, bb_, c.sol[mask]);
            c.sol_have |= 1 << mask;
        }
        return c.sol[mask];
    }

    /// The scaled normal equations of the terms of `mask` (prepared at gi).
    const Cell& cell(int mask, std::size_t gi) const {
        return (mask & kGmBit) ? cells_[gi] : fixed_;
    }

  private:
    // Q, N and K: every entry (the products (w·col_a)·col_b for a before b, and (w·col_a)·b)
    void prepare_fixed() {
        double raw[kTerms][kTerms], rh[kTerms];
#if defined(__SSE2__)
        const double *w = w_->data(), *q = d_.fixed[kQ].data(), *nn = d_.fixed[kN].data(),
                     *kk = d_.fixed[kK].data(), *b = d_.p.avar.data();
        const auto sums = fused_sums<9>(
            d_.p.tau.size(),
            [&](Eigen::Index i) {
                const __m128d wi = _mm_loadu_pd(w + i), qi = _mm_loadu_pd(q + i),
                              ni = _mm_loadu_pd(nn + i), ki = _mm_loadu_pd(kk + i),
                              bi = _mm_loadu_pd(b + i);
                const __m128d wq = _mm_mul_pd(wi, qi), wn = _mm_mul_pd(wi, ni),
                              wk = _mm_mul_pd(wi, ki);
                return Packets<9>{_mm_mul_pd(wq, qi), _mm_mul_pd(wq, ni), _mm_mul_pd(wq, ki),
                                  _mm_mul_pd(wn, ni), _mm_mul_pd(wn, ki), _mm_mul_pd(wk, ki),
                                  _mm_mul_pd(wq, bi), _mm_mul_pd(wn, bi), _mm_mul_pd(wk, bi)};
            },
            [&](Eigen::Index i) {
                const double wq = w[i] * q[i], wn = w[i] * nn[i], wk = w[i] * kk[i];
                return std::array<double, 9>{wq * q[i],  wq * nn[i], wq * kk[i],
                                             wn * nn[i], wn * kk[i], wk * kk[i],
                                             wq * b[i],  wn * b[i],  wk * b[i]};
            });
        raw[kQ][kQ] = sums[0], raw[kQ][kN] = sums[1], raw[kQ][kK] = sums[2];
        raw[kN][kN] = sums[3], raw[kN][kK] = sums[4], raw[kK][kK] = sums[5];
        rh[kQ] = sums[6], rh[kN] = sums[7], rh[kK] = sums[8];
#else
        for (int a : {kQ, kN, kK}) {
            rh[a] = h_sum(a, 0);
            for (int b : {kQ, kN, kK})
                if (b >= a) raw[a][b] = pair_sum(a, b, 0);
        }
#endif
        for (int a : {kQ, kN, kK}) {
            fixed_.scale[a] = raw[a][a] > 0 ? std::sqrt(raw[a][a]) : 1.0;
            fixed_.g[a][a] = raw[a][a] / (fixed_.scale[a] * fixed_.scale[a]);
            fixed_.h[a] = rh[a] / fixed_.scale[a];
        }
        for (int a : {kQ, kN, kK})
            for (int b : {kQ, kN, kK})
                if (b > a)
                    fixed_.g[a][b] = fixed_.g[b][a] =
                        raw[a][b] / (fixed_.scale[a] * fixed_.scale[b]);
        fixed_.have = (1 << kQ) | (1 << kN) | (1 << kK);
    }

    // The GM column's entries at gi: its own, its h, and its raw products with Q, N, K.
    void prepare_gm(Cell& c, std::size_t gi) {
        double gg, hg;
#if defined(__SSE2__)
        const double *w = w_->data(), *q = d_.fixed[kQ].data(), *nn = d_.fixed[kN].data(),
                     *kk = d_.fixed[kK].data(), *b = d_.p.avar.data(),
                     *g = d_.gm.col(static_cast<Eigen::Index>(gi)).data();
        const auto sums = fused_sums<5>(
            d_.p.tau.size(),
            [&](Eigen::Index i) {
                const __m128d wi = _mm_loadu_pd(w + i), gi2 = _mm_loadu_pd(g + i);
                const __m128d wg = _mm_mul_pd(wi, gi2);
                return Packets<5>{_mm_mul_pd(_mm_mul_pd(wi, _mm_loadu_pd(q + i)), gi2),
                                  _mm_mul_pd(_mm_mul_pd(wi, _mm_loadu_pd(nn + i)), gi2),
                                  _mm_mul_pd(wg, gi2), _mm_mul_pd(wg, _mm_loadu_pd(kk + i)),
                                  _mm_mul_pd(wg, _mm_loadu_pd(b + i))};
            },
            [&](Eigen::Index i) {
                const double wg = w[i] * g[i];
                return std::array<double, 5>{(w[i] * q[i]) * g[i], (w[i] * nn[i]) * g[i], wg * g[i],
                                             wg * kk[i], wg * b[i]};
            });
        c.raw_gm[kQ] = sums[0], c.raw_gm[kN] = sums[1], gg = sums[2], c.raw_gm[kK] = sums[3];
        hg = sums[4];
#else
        c.raw_gm[kQ] = pair_sum(kQ, kGM, gi), c.raw_gm[kN] = pair_sum(kN, kGM, gi);
        c.raw_gm[kK] = pair_sum(kGM, kK, gi);
        gg = pair_sum(kGM, kGM, gi), hg = h_sum(kGM, gi);
#endif
        c.scale[kGM] = gg > 0 ? std::sqrt(gg) : 1.0;
        c.g[kGM][kGM] = gg / (c.scale[kGM] * c.scale[kGM]);
        c.h[kGM] = hg / c.scale[kGM];
        for (int a : {kQ, kN, kK}) {
            c.g[a][kGM] = c.g[kGM][a] = c.raw_gm[a] / (a < kGM ? fixed_.scale[a] * c.scale[kGM]
                                                               : c.scale[kGM] * fixed_.scale[a]);
            c.h[a] = fixed_.h[a];
            c.scale[a] = fixed_.scale[a];
            for (int b : {kQ, kN, kK}) c.g[a][b] = fixed_.g[a][b];
        }
        c.have = generation_;
        c.sol_have = 0;
    }

    // Σ w·col_a·col_b and Σ w·col_a·b, as the products (w·col_a)·col_b summed by Eigen
    double pair_sum(int a, int b, std::size_t gi) const {
        return ((*w_ * d_.col(a, gi)) * d_.col(b, gi)).sum();
    }
    double h_sum(int a, std::size_t gi) const { return ((*w_ * d_.col(a, gi)) * d_.p.avar).sum(); }

    const Design& d_;
    const Eigen::ArrayXd* w_ = nullptr;
    double bb_ = 0.0;
    int generation_ = 0;                ///< a GM cell with `have` equal to it is of these weights
    Cell fixed_;                        ///< Q, N and K (`have`: computed)
    std::array<Cell, kMaxGrid> cells_;  ///< per τc: the GM column with the others
};

/// A model: its terms, and its subsets after the full set in the order of their mask over the
/// terms (the order the NNLS tries them in).
struct Model {
    std::vector<int> terms;
    int mask = 0;
    std::vector<int> subsets;
    explicit Model(std::vector<int> t) : terms(std::move(t)) {
        const int n = static_cast<int>(terms.size());
        for (int t : terms) mask |= 1 << t;
        for (int local = 1; local < (1 << n) - 1; ++local) {
            int s = 0;
            for (int j = 0; j < n; ++j)
                if (local & (1 << j)) s |= 1 << terms[static_cast<std::size_t>(j)];
            subsets.push_back(s);
        }
    }
};

// Non-negative least squares min |A x − b|, x ≥ 0, on the terms of a model (at most four), from
// the normal equations: the least-squares solution of every subset of the terms; the best one
// whose coefficients are all positive is the NNLS optimum (its support's unconstrained
// solution). The full set first: when its solution is positive it is the optimum; else the
// others, a later one kept only when its residual is smaller. Returns the residual; infinity
// when it cannot be below `bound`: no subset's residual is below the full set's unconstrained
// one, and that one exceeds the bound by more than the rounding of either.
double nnls_small(WeightedNormal& ne, const Model& model, std::size_t gi, double bound, Coef& x) {
    ne.prepare(model.mask, gi);
    double best_r = ne.bb();
    const SubsetSolution& full = ne.solution(model.mask, gi);
    const SubsetSolution* best = nullptr;
    if (full.positive && full.r < best_r) {
        best_r = full.r, best = &full;
        bool all_positive = true;
        for (int t : model.terms) all_positive = all_positive && full.x[t] > 0.0;
        if (all_positive) {
            x = full.x;
            return best_r;
        }
    }
    if (full.solved && full.r > bound + 1e-6 * ne.bb())
        return std::numeric_limits<double>::infinity();
    for (int mask : model.subsets) {
        const SubsetSolution& s = ne.solution(mask, gi);
        if (s.positive && s.r < best_r) best_r = s.r, best = &s;
    }
    x = best != nullptr ? best->x : Coef{};
    return best_r;
}

void finish_term_fit(const Design& d, const Model& model, const Coef& coef,
                     const WeightedNormal& ne, std::size_t gi, TermFit& f) {
    int active[kTerms], m = 0;
    for (int t : model.terms) {
        f.coef[t] = coef[t];
        if (coef[t] > 0) active[m++] = t;
    }
    if (f.coef[kGM] == 0.0) f.tau_c = 0.0;
    if (m > 0) {  // the formal covariance (AᵀWA)⁻¹ of the active coefficients
        const Cell& c = ne.cell(model.mask, gi);
        Small gs(m, m);
        for (int a = 0; a < m; ++a)
            for (int b = 0; b < m; ++b) gs(a, b) = c.g[active[a]][active[b]];
        const Small inv = gs.inverse();
        for (int a = 0; a < m; ++a) {
            const double s = c.scale[active[a]];
            f.var[active[a]] = inv(a, a) / (s * s);
        }
    }
    // each term's largest share of the model AVAR over the points (the columns at the chosen τc;
    // a term not in the model has a coefficient 0), as Eigen's array operations had it
    std::array<const double*, kTerms> col;
    for (int t = 0; t < kTerms; ++t) col[t] = d.col(t, gi).data();
    double total_max = -std::numeric_limits<double>::infinity();
    std::array<double, kTerms> share;
    share.fill(-std::numeric_limits<double>::infinity());
    for (Eigen::Index i = 0; i < d.p.tau.size(); ++i) {
        double part[kTerms], total = 0.0;
        for (int t = 0; t < kTerms; ++t) {
            part[t] = f.coef[t] * col[t][i];
            total += part[t];
        }
        total_max = std::max(total_max, total);
        const double den = std::max(total, 1e-300);
        for (int t = 0; t < kTerms; ++t) share[t] = std::max(share[t], part[t] / den);
    }
    for (int t = 0; t < kTerms; ++t) f.max_share[t] = total_max > 0 ? share[t] : 0.0;
}

/// How thoroughly a model is fitted: every `grid_stride`-th τc of the grid, `reweightings`.
struct FitEffort {
    int reweightings = 3;
    std::size_t grid_stride = 1;
};

// The model fitted: τc on the grid, weights first from the measured AVAR (the normal equations
// `first`, shared by the models), then from the model (reweightings).
TermFit fit_terms(const Design& d, WeightedNormal& first, const Model& model, const FitEffort& e) {
    const Points& p = d.p;
    const bool with_gm = (model.mask & kGmBit) != 0;
    const std::size_t grid_n = with_gm ? d.grid.size() : 1;
    TermFit f;
    Coef coef{};
    std::size_t best_gi = 0;
    Eigen::ArrayXd w;
    WeightedNormal later(d);
    WeightedNormal* ne = &first;
    for (int it = 0; it <= e.reweightings; ++it) {
        if (it > 0) {
            // w = 1/(ref·rel)² of the model's AVAR ref (at least 1e-300), point by point; the
            // terms in their order, one not in the model adding 0·(its column) = +0: no bit
            std::array<const double*, kTerms> col;
            for (int t = 0; t < kTerms; ++t) col[t] = d.col(t, best_gi).data();
            w.resize(p.tau.size());
            for (Eigen::Index i = 0; i < p.tau.size(); ++i) {
                double ref = 0.0;
                for (int t = 0; t < kTerms; ++t) ref += coef[t] * col[t][i];
                const double v = std::max(ref, 1e-300) * p.rel[i];
                w[i] = 1.0 / (v * v);
            }
            later.reset(w);
            ne = &later;
        }
        double best = std::numeric_limits<double>::infinity();
        // the whole grid first; after a reweighting, τc = 0 and the neighbourhood of the last
        // optimum (the weights move it by a grid step or two)
        const std::size_t prev = best_gi;
        for (std::size_t gi = 0; gi < grid_n; gi += e.grid_stride) {
            if (it > 0 && gi != 0 && gi + kNeighbourhood < prev) {  // on to the neighbourhood
                gi += (prev - kNeighbourhood - gi - 1) / e.grid_stride * e.grid_stride;
                continue;
            }
            if (it > 0 && gi > prev + kNeighbourhood) break;
            Coef c;
            const double chi2 = nnls_small(*ne, model, gi, best, c);
            if (chi2 < best) best = chi2, coef = c, best_gi = gi;
        }
        f.chi2 = best;
        f.tau_c = d.grid[best_gi];
    }
    f.params = static_cast<int>(model.terms.size()) + (with_gm ? 1 : 0);
    finish_term_fit(d, model, coef, *ne, best_gi, f);
    return f;
}

// The model of least Mallows Cp among those whose GM and K terms are visible.
TermFit select_model(const Points& p, const GmTable& table, const NoiseFitOptions& o,
                     const FitEffort& e) {
    static const std::array<Model, 4> models = {Model({kQ, kN}), Model({kQ, kN, kK}),
                                                Model({kQ, kN, kGM}), Model({kQ, kN, kGM, kK})};
    const Design d(p, table);
    const Eigen::ArrayXd w = (p.avar * p.rel).square().inverse();
    WeightedNormal first(d);
    first.reset(w);
    std::array<TermFit, 4> fits;
    for (std::size_t i = 0; i < models.size(); ++i) fits[i] = fit_terms(d, first, models[i], e);
    const TermFit& full = fits[3];
    const double n = static_cast<double>(p.tau.size());
    const double s2 = std::max(full.chi2 / std::max(n - full.params, 1.0), 1e-300);
    int best = 0;
    double best_cp = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < models.size(); ++i) {
        bool visible = true;
        for (int t : models[i].terms)
            if ((t == kGM || t == kK) && fits[i].max_share[t] <= o.min_share) visible = false;
        const double cp = fits[i].chi2 / s2 + 2.0 * fits[i].params;
        if ((visible || i == 0) && cp < best_cp) best_cp = cp, best = static_cast<int>(i);
    }
    return fits[best];
}

}  // namespace

namespace {

// The points from index `first` to the end of the fitted range.
Points points_of(const AllanCurve& c, std::size_t first, std::size_t last) {
    Points p;
    const auto n = static_cast<Eigen::Index>(last - first);
    p.tau.resize(n), p.avar.resize(n), p.rel.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        p.tau[i] = c.tau_s[first + i];
        p.avar[i] = std::max(c.avar[first + i], 1e-300);
        p.rel[i] = std::sqrt(2.0 / c.edf[first + i]);
    }
    return p;
}

std::string model_name(const TermFit& f) {
    std::string s = "Q+N";
    if (f.coef[kGM] > 0) s += "+GM";
    if (f.coef[kK] > 0) s += "+K";
    return s;
}

double chi2_per_dof(const TermFit& f, const Points& p) {
    return f.chi2 / std::max(static_cast<double>(p.tau.size()) - f.params, 1.0);
}

// value = √coef and its σ from the formal variance of coef, inflated.
void value_and_sigma(const TermFit& f, int t, double inflation, double& value, double& sigma) {
    value = std::sqrt(f.coef[t]);
    sigma = value > 0 ? inflation * std::sqrt(f.var[t]) / (2.0 * value) : 0.0;
}

NoiseFit to_noise_fit(const TermFit& f, const Points& p, double record_s,
                      const NoiseFitOptions& o) {
    NoiseFit r;
    r.fitted = true;
    r.model = model_name(f);
    value_and_sigma(f, kQ, o.sigma_inflation, r.quantization, r.quantization_sigma);
    value_and_sigma(f, kN, o.sigma_inflation, r.white, r.white_sigma);
    value_and_sigma(f, kGM, o.sigma_inflation, r.gm_sigma, r.gm_sigma_sigma);
    value_and_sigma(f, kK, o.sigma_inflation, r.random_walk, r.random_walk_sigma);
    if (r.gm_sigma > 0) {
        r.gm_correlation_s = f.tau_c;
        // the sample variance of a GM over L has a relative σ of √(2τc/L): σ̂ has half of it
        r.gm_sigma_sigma =
            std::max(r.gm_sigma_sigma, r.gm_sigma * std::sqrt(f.tau_c / (2.0 * record_s)));
    }
    r.from_s = p.tau[0];
    r.to_s = p.tau[p.tau.size() - 1];
    r.points = static_cast<int>(p.tau.size());
    r.chi2_per_dof = chi2_per_dof(f, p);
    r.fits_model = r.chi2_per_dof <= o.chi2_max;
    return r;
}

}  // namespace

double noise_model_avar(const NoiseFit& f, double t) noexcept {
    double v = 3.0 * f.quantization * f.quantization / (t * t) + f.white * f.white / t +
               f.random_walk * f.random_walk * t / 3.0;
    if (f.gm_sigma > 0 && f.gm_correlation_s > 0)
        v += f.gm_sigma * f.gm_sigma * gauss_markov_avar(t, f.gm_correlation_s);
    return v;
}

NoiseFit fit_noise(const AllanCurve& c, const NoiseFitOptions& o) {
    const double record_s = static_cast<double>(c.ticks) * c.period_s;
    const double end_s = o.range_end_fraction * record_s;
    std::size_t first = c.tau_s.size(), last = 0;
    NoiseFit out;
    for (std::size_t i = 0; i < c.tau_s.size() && c.tau_s[i] <= end_s; ++i) {
        last = i + 1;
        const double share = o.quantum * o.quantum / (4.0 * c.tau_s[i] * c.tau_s[i]) / c.avar[i];
        if (first == c.tau_s.size() && share <= o.quantization_share) first = i;
        const double adev = std::sqrt(c.avar[i]);
        if (out.allan_min == 0.0 || adev < out.allan_min)
            out.allan_min = adev, out.allan_min_tau_s = c.tau_s[i];
    }
    // fitted = false: too short a record (fewer than 8 points or less than a decade of T)
    if (first >= last || last - first < 8 || c.tau_s[last - 1] < 10.0 * c.tau_s[first]) return out;
    const FitEffort full{o.reweightings, 1};
    Points p = points_of(c, first, last);
    TermFit f = select_model(p, gm_table(c, first, last, p), o, full);
    // Unmodelled motion at short T (vibration, dither, rocking): move the start up.
    while (chi2_per_dof(f, p) > o.chi2_max && first + 1 < last &&
           c.tau_s[first + 1] * std::pow(10.0, o.min_decades) <= end_s && last - first > 8) {
        ++first;
        Points q = points_of(c, first, last);
        f = select_model(q, gm_table(c, first, last, q), o, full);
        p = std::move(q);
    }
    NoiseFit r = to_noise_fit(f, p, record_s, o);
    r.allan_min = out.allan_min;
    r.allan_min_tau_s = out.allan_min_tau_s;
    return r;
}

}  // namespace sinsalign
