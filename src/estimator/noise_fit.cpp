// The fit of the noise terms to an Allan curve (allan.hpp; the rules and their figures:
// docs/noise.md). Weighted non-negative least squares in (Q², N², σ², K²) on a grid of the
// Gauss-Markov correlation time, reweighted from the model, the model chosen by Mallows' Cp.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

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

/// The columns of every term on the points, computed once per set of points: Q, N, K, and the
/// Gauss-Markov column at every τc of the grid (index 0: τc = 0, a zero column).
struct Design {
    const Points& p;
    std::vector<double> grid;
    std::array<Eigen::ArrayXd, kTerms> fixed;  ///< kGM unused
    std::vector<Eigen::ArrayXd> gm;
    explicit Design(const Points& pts) : p(pts), grid(tau_c_grid(pts)) {
        for (int t : {kQ, kN, kK}) fixed[t] = column(t, p.tau, 0.0);
        for (double tc : grid) gm.push_back(column(kGM, p.tau, tc));
    }
    const Eigen::ArrayXd& col(int term, std::size_t grid_index) const {
        return term == kGM ? gm[grid_index] : fixed[term];
    }
};

using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kTerms, kTerms>;
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kTerms, 1>;

/// The weighted normal equations of a model, its columns scaled to unit norm: G = DᵀAᵀWAD,
/// h = DᵀAᵀWb, bb = bᵀWb (W = 1/σ², D = the columns' inverse norms).
struct Normal {
    Small g;
    SmallVec h, scale;
    double bb = 0.0;
};

Normal normal_equations(const Design& d, const std::vector<int>& terms, std::size_t gi,
                        const Eigen::ArrayXd& w) {
    const auto k = static_cast<Eigen::Index>(terms.size());
    Normal ne;
    ne.g.resize(k, k);
    ne.h.resize(k);
    ne.scale.resize(k);
    const Eigen::ArrayXd wb = w * d.p.avar;
    ne.bb = (wb * d.p.avar).sum();
    for (Eigen::Index j = 0; j < k; ++j) {
        const Eigen::ArrayXd wc = w * d.col(terms[static_cast<std::size_t>(j)], gi);
        for (Eigen::Index l = j; l < k; ++l)
            ne.g(j, l) = ne.g(l, j) = (wc * d.col(terms[static_cast<std::size_t>(l)], gi)).sum();
        ne.h[j] = (wc * d.p.avar).sum();
    }
    for (Eigen::Index j = 0; j < k; ++j) ne.scale[j] = ne.g(j, j) > 0 ? std::sqrt(ne.g(j, j)) : 1.0;
    for (Eigen::Index j = 0; j < k; ++j) {
        ne.h[j] /= ne.scale[j];
        for (Eigen::Index l = 0; l < k; ++l) ne.g(j, l) /= ne.scale[j] * ne.scale[l];
    }
    return ne;
}

// The least-squares solution on the columns of `mask`; kept in x (unscaled) when all its
// coefficients are positive and its residual bᵀWb − hᵀx is below best_r.
void try_subset(const Normal& ne, int mask, SmallVec& x, double& best_r) {
    const int n = static_cast<int>(ne.h.size());
    int cols[kTerms], m = 0;
    for (int j = 0; j < n; ++j)
        if (mask & (1 << j)) cols[m++] = j;
    Small gs(m, m);
    SmallVec hs(m);
    for (int a = 0; a < m; ++a) {
        hs[a] = ne.h[cols[a]];
        for (int b = 0; b < m; ++b) gs(a, b) = ne.g(cols[a], cols[b]);
    }
    const Eigen::LLT<Small> llt(gs);
    if (llt.info() != Eigen::Success) return;  // a zero or dependent column
    const SmallVec xs = llt.solve(hs);
    if (!xs.allFinite() || (xs.array() <= 0.0).any()) return;
    const double r = std::max(ne.bb - hs.dot(xs), 0.0);
    if (r >= best_r) return;
    best_r = r;
    x.setZero();
    for (int a = 0; a < m; ++a) x[cols[a]] = xs[a] / ne.scale[cols[a]];
}

// Non-negative least squares min |A x − b|, x ≥ 0, for at most four columns, from the normal
// equations: the least-squares solution of every subset of columns; the best one whose
// coefficients are all positive is the NNLS optimum (its support's unconstrained solution). The
// full set first: when its solution is positive it is the optimum. Returns the residual.
double nnls_small(const Normal& ne, SmallVec& x) {
    const int n = static_cast<int>(ne.h.size());
    const int full = (1 << n) - 1;
    x = SmallVec::Zero(n);
    double best_r = ne.bb;
    try_subset(ne, full, x, best_r);
    if ((x.array() > 0.0).all()) return best_r;
    for (int mask = 1; mask < full; ++mask) try_subset(ne, mask, x, best_r);
    return best_r;
}

void finish_term_fit(const Design& d, const std::vector<int>& terms, const SmallVec& coef,
                     const Normal& ne, TermFit& f) {
    int active[kTerms], m = 0;
    for (std::size_t j = 0; j < terms.size(); ++j) {
        f.coef[terms[j]] = coef[static_cast<Eigen::Index>(j)];
        if (coef[static_cast<Eigen::Index>(j)] > 0) active[m++] = static_cast<int>(j);
    }
    if (f.coef[kGM] == 0.0) f.tau_c = 0.0;
    if (m > 0) {  // the formal covariance (AᵀWA)⁻¹ of the active coefficients
        Small gs(m, m);
        for (int a = 0; a < m; ++a)
            for (int b = 0; b < m; ++b) gs(a, b) = ne.g(active[a], active[b]);
        const Small inv = gs.inverse();
        for (int a = 0; a < m; ++a) {
            const double s = ne.scale[active[a]];
            f.var[terms[static_cast<std::size_t>(active[a])]] = inv(a, a) / (s * s);
        }
    }
    Eigen::ArrayXd total = Eigen::ArrayXd::Zero(d.p.tau.size());
    std::array<Eigen::ArrayXd, kTerms> part;
    for (int t = 0; t < kTerms; ++t) {
        part[t] = f.coef[t] * column(t, d.p.tau, f.tau_c);
        total += part[t];
    }
    for (int t = 0; t < kTerms; ++t)
        f.max_share[t] = total.maxCoeff() > 0 ? (part[t] / total.max(1e-300)).maxCoeff() : 0.0;
}

/// How thoroughly a model is fitted: every `grid_stride`-th τc of the grid, `reweightings`.
struct FitEffort {
    int reweightings = 3;
    std::size_t grid_stride = 1;
};

// The model `terms` fitted: τc on the grid, weights first from the measured AVAR, then from
// the model (reweightings).
TermFit fit_terms(const Design& d, const std::vector<int>& terms, const FitEffort& e) {
    const Points& p = d.p;
    const bool with_gm = std::find(terms.begin(), terms.end(), kGM) != terms.end();
    const std::size_t grid_n = with_gm ? d.grid.size() : 1;
    Eigen::ArrayXd ref = p.avar;
    TermFit f;
    SmallVec coef;
    Normal best_ne;
    std::size_t best_gi = 0;
    for (int it = 0; it <= e.reweightings; ++it) {
        const Eigen::ArrayXd w = (ref * p.rel).square().inverse();
        double best = std::numeric_limits<double>::infinity();
        // the whole grid first; after a reweighting, τc = 0 and the neighbourhood of the last
        // optimum (the weights move it by a grid step or two)
        const std::size_t prev = best_gi;
        for (std::size_t gi = 0; gi < grid_n; gi += e.grid_stride) {
            if (it > 0 && gi != 0 && (gi + kNeighbourhood < prev || gi > prev + kNeighbourhood))
                continue;
            Normal ne = normal_equations(d, terms, gi, w);
            SmallVec c;
            const double chi2 = nnls_small(ne, c);
            if (chi2 < best) best = chi2, coef = c, best_ne = std::move(ne), best_gi = gi;
        }
        f.chi2 = best;
        f.tau_c = d.grid[best_gi];
        ref = Eigen::ArrayXd::Zero(p.tau.size());
        for (std::size_t j = 0; j < terms.size(); ++j)
            ref += coef[static_cast<Eigen::Index>(j)] * d.col(terms[j], best_gi);
        ref = ref.max(1e-300);
    }
    f.params = static_cast<int>(terms.size()) + (with_gm ? 1 : 0);
    finish_term_fit(d, terms, coef, best_ne, f);
    return f;
}

// The model of least Mallows Cp among those whose GM and K terms are visible.
TermFit select_model(const Points& p, const NoiseFitOptions& o, const FitEffort& e) {
    static const std::array<std::vector<int>, 4> models = {
        std::vector<int>{kQ, kN}, std::vector<int>{kQ, kN, kK}, std::vector<int>{kQ, kN, kGM},
        std::vector<int>{kQ, kN, kGM, kK}};
    const Design d(p);
    std::array<TermFit, 4> fits;
    for (std::size_t i = 0; i < models.size(); ++i) fits[i] = fit_terms(d, models[i], e);
    const TermFit& full = fits[3];
    const double n = static_cast<double>(p.tau.size());
    const double s2 = std::max(full.chi2 / std::max(n - full.params, 1.0), 1e-300);
    int best = 0;
    double best_cp = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < models.size(); ++i) {
        bool visible = true;
        for (int t : models[i])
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
    TermFit f = select_model(p, o, full);
    // Unmodelled motion at short T (vibration, dither, rocking): move the start up.
    while (chi2_per_dof(f, p) > o.chi2_max && first + 1 < last &&
           c.tau_s[first + 1] * std::pow(10.0, o.min_decades) <= end_s && last - first > 8) {
        ++first;
        Points q = points_of(c, first, last);
        f = select_model(q, o, full);
        p = std::move(q);
    }
    NoiseFit r = to_noise_fit(f, p, record_s, o);
    r.allan_min = out.allan_min;
    r.allan_min_tau_s = out.allan_min_tau_s;
    return r;
}

}  // namespace sinsalign
