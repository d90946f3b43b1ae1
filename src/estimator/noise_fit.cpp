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

// Non-negative least squares min |A x − b|, x ≥ 0, for at most four columns: the least-squares
// solution of every subset of columns; the best one whose coefficients are all positive is the
// NNLS optimum (its support's unconstrained solution).
Eigen::VectorXd nnls_small(const Eigen::MatrixXd& a, const Eigen::VectorXd& b) {
    const int n = static_cast<int>(a.cols());
    Eigen::VectorXd best = Eigen::VectorXd::Zero(n);
    double best_r = b.squaredNorm();
    for (int mask = 1; mask < (1 << n); ++mask) {
        std::vector<int> cols;
        for (int j = 0; j < n; ++j)
            if (mask & (1 << j)) cols.push_back(j);
        Eigen::MatrixXd s(a.rows(), static_cast<Eigen::Index>(cols.size()));
        for (std::size_t j = 0; j < cols.size(); ++j) s.col(j) = a.col(cols[j]);
        const Eigen::VectorXd x = s.colPivHouseholderQr().solve(b);
        if ((x.array() <= 0.0).any()) continue;
        const double r = (s * x - b).squaredNorm();
        if (r < best_r) {
            best_r = r;
            best.setZero();
            for (std::size_t j = 0; j < cols.size(); ++j) best[cols[j]] = x[j];
        }
    }
    return best;
}

// One weighted NNLS at a fixed τc: coefficients (in the order of `terms`) and χ².
double solve_at(const Points& p, const std::vector<int>& terms, double tau_c,
                const Eigen::ArrayXd& sigma, Eigen::VectorXd& coef, Eigen::MatrixXd& a) {
    a.resize(p.tau.size(), static_cast<Eigen::Index>(terms.size()));
    for (std::size_t j = 0; j < terms.size(); ++j)
        a.col(j) = (column(terms[j], p.tau, tau_c) / sigma).matrix();
    const Eigen::VectorXd b = (p.avar / sigma).matrix();
    Eigen::VectorXd scale = a.colwise().norm().transpose();
    for (Eigen::Index j = 0; j < scale.size(); ++j)
        if (scale[j] == 0.0) scale[j] = 1.0;
    coef = nnls_small(a * scale.cwiseInverse().asDiagonal(), b).cwiseQuotient(scale);
    return (a * coef - b).squaredNorm();
}

std::vector<double> tau_c_grid(const Points& p, bool with_gm) {
    std::vector<double> grid{0.0};
    const double lo = 10.0 * p.tau[0], hi = p.tau[p.tau.size() - 1] / (2.0 * kPeakOfGm);
    if (!with_gm || hi <= lo) return grid;
    for (int i = 0; i < kTauGrid; ++i)
        grid.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (kTauGrid - 1)));
    return grid;
}

void finish_term_fit(const Points& p, const std::vector<int>& terms, const Eigen::VectorXd& coef,
                     const Eigen::MatrixXd& a, TermFit& f) {
    std::vector<Eigen::Index> active;
    for (std::size_t j = 0; j < terms.size(); ++j) {
        f.coef[terms[j]] = coef[j];
        if (coef[j] > 0) active.push_back(static_cast<Eigen::Index>(j));
    }
    if (f.coef[kGM] == 0.0) f.tau_c = 0.0;
    if (!active.empty()) {
        Eigen::MatrixXd s(a.rows(), static_cast<Eigen::Index>(active.size()));
        for (std::size_t j = 0; j < active.size(); ++j) s.col(j) = a.col(active[j]);
        const Eigen::MatrixXd cov = (s.transpose() * s).inverse();
        for (std::size_t j = 0; j < active.size(); ++j) f.var[terms[active[j]]] = cov(j, j);
    }
    Eigen::ArrayXd total = Eigen::ArrayXd::Zero(p.tau.size());
    std::array<Eigen::ArrayXd, kTerms> part;
    for (int t = 0; t < kTerms; ++t) {
        part[t] = f.coef[t] * column(t, p.tau, f.tau_c);
        total += part[t];
    }
    for (int t = 0; t < kTerms; ++t)
        f.max_share[t] = total.maxCoeff() > 0 ? (part[t] / total.max(1e-300)).maxCoeff() : 0.0;
}

// The model `terms` fitted: τc on the grid, weights first from the measured AVAR, then from
// the model (reweightings).
TermFit fit_terms(const Points& p, const std::vector<int>& terms, int reweightings) {
    const bool with_gm = std::find(terms.begin(), terms.end(), kGM) != terms.end();
    const std::vector<double> grid = tau_c_grid(p, with_gm);
    Eigen::ArrayXd ref = p.avar;
    TermFit f;
    Eigen::VectorXd coef;
    Eigen::MatrixXd a;
    for (int it = 0; it <= reweightings; ++it) {
        const Eigen::ArrayXd sigma = ref * p.rel;
        double best = std::numeric_limits<double>::infinity();
        for (double tc : grid) {
            Eigen::VectorXd c;
            Eigen::MatrixXd m;
            const double chi2 = solve_at(p, terms, tc, sigma, c, m);
            if (chi2 < best) best = chi2, coef = c, a = m, f.tau_c = tc;
        }
        f.chi2 = best;
        ref = Eigen::ArrayXd::Zero(p.tau.size());
        for (std::size_t j = 0; j < terms.size(); ++j)
            ref += coef[j] * column(terms[j], p.tau, f.tau_c);
        ref = ref.max(1e-300);
    }
    f.params = static_cast<int>(terms.size()) + (with_gm ? 1 : 0);
    finish_term_fit(p, terms, coef, a, f);
    return f;
}

// The model of least Mallows Cp among those whose GM and K terms are visible.
TermFit select_model(const Points& p, const NoiseFitOptions& o) {
    static const std::array<std::vector<int>, 4> models = {
        std::vector<int>{kQ, kN}, std::vector<int>{kQ, kN, kK}, std::vector<int>{kQ, kN, kGM},
        std::vector<int>{kQ, kN, kGM, kK}};
    std::array<TermFit, 4> fits;
    for (std::size_t i = 0; i < models.size(); ++i)
        fits[i] = fit_terms(p, models[i], o.reweightings);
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
    Points p = points_of(c, first, last);
    TermFit f = select_model(p, o);
    // Unmodelled motion at short T (vibration, dither, rocking): move the start up.
    while (chi2_per_dof(f, p) > o.chi2_max && first + 1 < last &&
           c.tau_s[first + 1] * std::pow(10.0, o.min_decades) <= end_s && last - first > 8) {
        ++first;
        Points q = points_of(c, first, last);
        f = select_model(q, o);
        p = std::move(q);
    }
    NoiseFit r = to_noise_fit(f, p, record_s, o);
    r.allan_min = out.allan_min;
    r.allan_min_tau_s = out.allan_min_tau_s;
    return r;
}

}  // namespace sinsalign
