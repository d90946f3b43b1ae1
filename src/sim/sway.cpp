#include "sinsalign/sim/sway.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sinsalign/core/numerics.hpp"
#include "sinsalign/sim/sensor_sim.hpp"

namespace sinsalign {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
/// sin, cos ωt are re-synchronised with their exact values every kResync ticks.
constexpr int kResync = 64;
/// The remainder's grid: 2π · 2 f_max · H at most this (the remainder's fastest part is at 2f).
constexpr double kCoarseStep = 0.26;
/// The random samples: ⅔ ζ ω_n H_s (the share of θ̇_r's variance the cubic leaves out) and
/// ω_n H_s at most these.
constexpr double kSampleDeficit = 2e-3;
constexpr double kSampleSmooth = 0.1;
constexpr int kMaxSample = 1000;
/// 3-point Gauss–Legendre on [0, 1].
constexpr double kGaussNode[3] = {0.5 - 0.3872983346207416885, 0.5, 0.5 + 0.3872983346207416885};
constexpr double kGaussWeight[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};

void require(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("SwayMotion: " + what);
}
bool finite(const Vec3& v) { return v.allFinite(); }

/// A = sinφ/φ, B = (1 − cosφ)/φ², C = (φ − sinφ)/φ³ and 1 − A of φ² = p2; series below
/// φ = 1e-2 (the first term left out is below 1e-22 there).
struct So3Coeffs {
    double a, b, c, one_minus_a;
};
inline So3Coeffs so3_coeffs(double p2) noexcept {
    So3Coeffs k;
    if (p2 < 1e-4) {
        k.one_minus_a = p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0)));
        k.a = 1.0 - k.one_minus_a;
        k.b = 0.5 * (1.0 - p2 / 12.0 * (1.0 - p2 / 30.0 * (1.0 - p2 / 56.0 * (1.0 - p2 / 90.0))));
        k.c = (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0 * (1.0 - p2 / 110.0)))) / 6.0;
    } else {
        const double phi = std::sqrt(p2);
        const double s = std::sin(phi);
        const double h = std::sin(0.5 * phi);
        k.a = s / phi;
        k.one_minus_a = 1.0 - k.a;
        k.b = 2.0 * h * h / p2;
        k.c = (phi - s) / (p2 * phi);
    }
    return k;
}

inline void put(Array6& v, const Vec3& g, const Vec3& a) noexcept {
    v.head<3>() = g.array();
    v.tail<3>() = a.array();
}

int clamp_ticks(double ticks, int max) noexcept {
    if (!(ticks >= 1.0)) return 1;
    return ticks >= static_cast<double>(max) ? max : static_cast<int>(ticks);
}
}  // namespace

bool SwayParams::any() const noexcept {
    return amplitude_rad.cwiseAbs().maxCoeff() > 0.0 || random_rms_rad.cwiseAbs().maxCoeff() > 0.0;
}

SecondOrderDiscrete discretize_second_order(double wn, double zeta, double step_s) {
    if (!(std::isfinite(wn) && wn > 0.0 && std::isfinite(zeta) && zeta > 0.0 &&
          std::isfinite(step_s) && step_s > 0.0))
        throw std::invalid_argument("discretize_second_order: ω_n, ζ and the step must be > 0");
    Eigen::Matrix2d a;
    a << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
    // the scale of A's eigenvalues: max(ω_n, 2ζω_n); halve the step until it is below 1/32
    const double scale = wn * std::max(1.0, 2.0 * zeta);
    int squarings = 0;
    double h = step_s;
    while (scale * h > 1.0 / 32.0 && squarings < 60) {
        h *= 0.5;
        ++squarings;
    }
    // Taylor series: Φ = Σ (Ah)^k / k!, Q = Σ C_k h^{k+1}/(k+1)!, C_0 = diag(0, q),
    // C_{k+1} = A C_k + C_k Aᵀ, q = 4ζω_n³ (unit stationary variance of θ).
    Eigen::Matrix2d phi = Eigen::Matrix2d::Identity();
    Eigen::Matrix2d term = Eigen::Matrix2d::Identity();
    Eigen::Matrix2d ck;
    ck << 0.0, 0.0, 0.0, 4.0 * zeta * wn * wn * wn;
    double coef = h;  // h^{k+1}/(k+1)!
    Eigen::Matrix2d q = ck * coef;
    for (int k = 1; k <= 24; ++k) {
        term = term * a * (h / k);
        phi += term;
        ck = a * ck + ck * a.transpose();
        coef *= h / (k + 1);
        q += ck * coef;
    }
    for (int i = 0; i < squarings; ++i) {  // x over 2h: Φ² and Φ Q Φᵀ + Q
        q = phi * q * phi.transpose() + q;
        phi = phi * phi;
    }
    q(1, 0) = q(0, 1) = 0.5 * (q(0, 1) + q(1, 0));
    return {phi, q};
}

SwayMotion::SwayMotion(const SwayParams& p, const Site& site, const Quat& q_0_1_mean, double t1_s,
                       std::uint64_t seed)
    : p_(p), q_0_1m_(q_0_1_mean.normalized()), t1_s_(t1_s), rng_(seed) {
    require(std::isfinite(t1_s) && t1_s > 0.0, "t1_s must be finite and > 0");
    require(finite(p.amplitude_rad) && finite(p.phase_rad) && finite(p.lever_arm_m) &&
                std::isfinite(p.frequency_hz) && p.frequency_hz >= 0.0,
            "amplitudes, phases, lever arm must be finite and the frequency >= 0");
    require(finite(p.random_rms_rad) && p.random_rms_rad.minCoeff() >= 0.0,
            "random RMS must be finite and >= 0");
    omega_1n_ = to_turned(q_0_1m_, site.omega_0);
    a_1n_ = to_turned(q_0_1m_, site.a_0);
    omega_ = kTwoPi * p.frequency_hz;
    f_t1_ = p.frequency_hz * t1_s;
    harmonic_ = p.amplitude_rad.cwiseAbs().maxCoeff() > 0.0;
    random_ = p.random_rms_rad.maxCoeff() > 0.0;
    if (random_)
        require(std::isfinite(p.random_frequency_hz) && p.random_frequency_hz > 0.0 &&
                    std::isfinite(p.random_damping) && p.random_damping > 0.0,
                "a random sway needs random_frequency_hz > 0 and random_damping > 0");
    setup_grid();
    setup_harmonic();
    if (random_) setup_random();
    start_at_zero();
}

void SwayMotion::setup_grid() noexcept {
    // the remainder's fastest part: products of the sway with itself, at twice its frequencies;
    // the random part's cubic pieces count as 4 f_n (its driving noise reaches past f_n)
    const double f_max =
        std::max(harmonic_ ? p_.frequency_hz : 0.0, random_ ? 4.0 * p_.random_frequency_hz : 0.0);
    int mc = kMaxCoarse;
    if (f_max > 0.0) mc = clamp_ticks(kCoarseStep / (kTwoPi * 2.0 * f_max * t1_s_), kMaxCoarse);
    int ms = mc;
    if (random_) {
        const double wn = kTwoPi * p_.random_frequency_hz;
        const double hs =
            std::min(1.5 * kSampleDeficit / (p_.random_damping * wn), kSampleSmooth / wn);
        const int ms_max = clamp_ticks(hs / t1_s_, kMaxSample);
        if (ms_max < mc) mc = ms_max;
        ms = mc * (ms_max / mc);
    }
    m_coarse_ = mc;
    m_sample_ = ms;
    h_coarse_s_ = static_cast<double>(mc) * t1_s_;
    h_sample_s_ = static_cast<double>(ms) * t1_s_;
    inv_h_sample_ = 1.0 / h_sample_s_;
    cos_node_ = std::cos(omega_ * h_coarse_s_);
    sin_node_ = std::sin(omega_ * h_coarse_s_);
    for (int q = 0; q < 3; ++q) {
        gl_cos_[q] = std::cos(kGaussNode[q] * omega_ * h_coarse_s_);
        gl_sin_[q] = std::sin(kGaussNode[q] * omega_ * h_coarse_s_);
    }
}

void SwayMotion::setup_harmonic() noexcept {
    hp_ = p_.amplitude_rad.cwiseProduct(p_.phase_rad.array().cos().matrix());
    hq_ = p_.amplitude_rad.cwiseProduct(p_.phase_rad.array().sin().matrix());
    if (p_.frequency_hz > 0.0) {
        // The first-order part of the cumulative, closed form (docs/sway.md):
        //   gyro  θ(t) − θ(0) − Θ(t) × Ω_1n,
        //   accel −Θ(t) × a_1n + (θ̇(t) − θ̇(0)) × r + 2 Ω_1n × ((θ(t) − θ(0)) × r),
        // Θ(t) = ∫_0^t θ = (P (1 − cos ωt) + Q sin ωt)/ω: sin ωt and cos ωt − 1 times these.
        const Vec3& o = omega_1n_;
        const Vec3& a = a_1n_;
        const Vec3& r = p_.lever_arm_m;
        const double w = omega_;
        put(lin_s_, hp_ - hq_.cross(o) / w,
            a.cross(hq_) / w - w * hq_.cross(r) + 2.0 * o.cross(hp_.cross(r)));
        put(lin_c_, hq_ + hp_.cross(o) / w,
            -a.cross(hp_) / w + w * hp_.cross(r) + 2.0 * o.cross(hq_.cross(r)));
    } else {  // θ_h = Q, constant: Θ(t) = Q t
        hp_.setZero();
        put(lin_t_, -hq_.cross(omega_1n_), a_1n_.cross(hq_));
    }
    cos_step_ = std::cos(omega_ * t1_s_);
    sin_step_ = std::sin(omega_ * t1_s_);
    resync_in_ = kResync;
}

void SwayMotion::setup_random() {
    const double wn = kTwoPi * p_.random_frequency_hz;
    disc_ = discretize_second_order(wn, p_.random_damping, h_sample_s_);
    const double l00 = std::sqrt(std::max(0.0, disc_.q(0, 0)));
    const double l10 = l00 > 0.0 ? disc_.q(1, 0) / l00 : 0.0;
    const double l11 = std::sqrt(std::max(0.0, disc_.q(1, 1) - l10 * l10));
    chol_ << l00, 0.0, l10, l11;
    for (int i = 0; i < 3; ++i) {  // stationary start: θ ~ N(0, σ²), θ̇ ~ N(0, ω_n² σ²)
        const double s = p_.random_rms_rad[i];
        if (!(s > 0.0)) continue;
        const double n1 = rng_.normal();
        const double n2 = rng_.normal();
        x1_[i] = s * n1;
        v1_[i] = s * wn * n2;
    }
    xr_0_ = x1_;
    vr_0_ = v1_;
    draw_sample();  // the first sample interval [0, H_s]
}

void SwayMotion::draw_sample() noexcept {
    x0_ = x1_;
    v0_ = v1_;
    for (int i = 0; i < 3; ++i) {  // the exact transition over H_s
        const double s = p_.random_rms_rad[i];
        if (!(s > 0.0)) continue;
        const double n1 = rng_.normal();
        const double n2 = rng_.normal();
        x1_[i] = disc_.phi(0, 0) * x0_[i] + disc_.phi(0, 1) * v0_[i] + s * chol_(0, 0) * n1;
        v1_[i] = disc_.phi(1, 0) * x0_[i] + disc_.phi(1, 1) * v0_[i] +
                 s * (chol_(1, 0) * n1 + chol_(1, 1) * n2);
    }
    // the cubic Hermite of the two states in τ = (t − t_start)/H_s
    const double h = h_sample_s_;
    rc_[0] = x0_;
    rc_[1] = h * v0_;
    rc_[2] = 3.0 * (x1_ - x0_) - h * (2.0 * v0_ + v1_);
    rc_[3] = 2.0 * (x0_ - x1_) + h * (v0_ + v1_);
    random_lin_coeffs();
}

void SwayMotion::random_lin_coeffs() noexcept {
    // The random part's first-order cumulative on this interval, a quartic in τ:
    //   gyro  θ_r − θ_r(0) − R × Ω_1n,
    //   accel −R × a_1n + (θ̇_r − θ̇_r(0)) × r + 2 Ω_1n × ((θ_r − θ_r(0)) × r),
    // R = ∫_0^t θ_r = R(t_start) + H_s Σ rc_k τ^{k+1}/(k + 1).
    const double h = h_sample_s_;
    const Vec3& o = omega_1n_;
    const Vec3& a = a_1n_;
    const Vec3& r = p_.lever_arm_m;
    const Vec3 r0 = r_int_ + r_int_c_;
    Vec3 th[5], thd[5], big[5];  // coefficients of τ^k
    for (int k = 0; k < 5; ++k) {
        th[k] = k <= 3 ? rc_[k] : Vec3::Zero();
        thd[k] = k <= 2 ? Vec3(static_cast<double>(k + 1) * rc_[k + 1] / h) : Vec3::Zero();
        big[k] = k == 0 ? r0 : Vec3(h * rc_[k - 1] / static_cast<double>(k));
    }
    th[0] -= xr_0_;
    thd[0] -= vr_0_;
    for (int k = 0; k < 5; ++k) {
        lin_[k].head<3>() = (th[k] - big[k].cross(o)).array();
        lin_[k].tail<3>() =
            (a.cross(big[k]) + thd[k].cross(r) + 2.0 * o.cross(th[k].cross(r))).array();
    }
}

void SwayMotion::random_state(double tau, Vec3& th, Vec3& thd, Vec3& thdd) const noexcept {
    const double ih = inv_h_sample_;
    th = rc_[0] + tau * (rc_[1] + tau * (rc_[2] + tau * rc_[3]));
    thd = (rc_[1] + tau * (2.0 * rc_[2] + (3.0 * tau) * rc_[3])) * ih;
    thdd = (2.0 * rc_[2] + (6.0 * tau) * rc_[3]) * (ih * ih);
}

void SwayMotion::harmonic_state(double s, double c, Vec3& th, Vec3& thd) const noexcept {
    if (p_.frequency_hz > 0.0) {
        th = hp_ * s + hq_ * c;
        thd = omega_ * (hp_ * c - hq_ * s);
    } else {
        th = hq_;
        thd.setZero();
    }
}

void SwayMotion::motion_at(double s, double c, double tau, Vec3& th, Vec3& thd,
                           Vec3& thdd) const noexcept {
    th.setZero();
    thd.setZero();
    thdd.setZero();
    if (harmonic_) {
        harmonic_state(s, c, th, thd);
        thdd = -(omega_ * omega_) * th;
    }
    if (random_) {
        Vec3 rt, rtd, rtdd;
        random_state(tau, rt, rtd, rtdd);
        th += rt;
        thd += rtd;
        thdd += rtdd;
    }
}

namespace {
inline void cross(const double* u, const double* v, double* o) noexcept {
    o[0] = u[1] * v[2] - u[2] * v[1];
    o[1] = u[2] * v[0] - u[0] * v[2];
    o[2] = u[0] * v[1] - u[1] * v[0];
}
}  // namespace

void SwayMotion::remainder(const Vec3& th_v, const Vec3& thd_v, const Vec3* thdd_v, double* n,
                           double* v, double* v_dot) const noexcept {
    // The exact rates minus their first-order parts θ̇ − θ × Ω_1n and −θ × a_1n + θ̈ × r +
    // 2 Ω_1n × (θ̇ × r) (docs/sway.md); w = ω_rel − θ̇, whose [w × r] (v) is telescoped like
    // θ̈ × r. Plain arrays: this is the simulation's inner loop.
    const double* th = th_v.data();
    const double* thd = thd_v.data();
    const double* o = omega_1n_.data();
    const double* a = a_1n_.data();
    const double* r = p_.lever_arm_m.data();
    const So3Coeffs k = so3_coeffs(th_v.squaredNorm());
    double txd[3], u[3], w[3], om[3], txo[3], tto[3], txa[3], tta[3], wxr[3], owr[3], wr[3],
        o_wr[3], d_o[3], dow[3];
    cross(th, thd, txd);
    cross(th, txd, u);
    for (int i = 0; i < 3; ++i) {
        w[i] = k.c * u[i] - k.b * txd[i];
        om[i] = thd[i] + w[i];
    }
    cross(th, o, txo);
    cross(th, txo, tto);
    cross(th, a, txa);
    cross(th, txa, tta);
    cross(om, r, wxr);
    cross(om, wxr, owr);
    cross(w, r, wr);
    cross(o, wr, o_wr);
    for (int i = 0; i < 3; ++i) {
        const double d_nl = k.one_minus_a * txo[i] + k.b * tto[i];  // RᵀΩ − Ω + θ × Ω
        n[i] = w[i] + d_nl;
        d_o[i] = d_nl - txo[i];
    }
    cross(d_o, wxr, dow);
    for (int i = 0; i < 3; ++i)
        n[3 + i] = ((k.one_minus_a * txa[i] + k.b * tta[i]) + owr[i]) + 2.0 * (o_wr[i] + dow[i]);
    if (!v) return;
    // ẇ to the order that matters (the B', C' terms are of fourth order), for v's derivative
    const double* thdd = thdd_v->data();
    double txdd[3], a1[3], a2[3], wd[3];
    cross(th, thdd, txdd);
    cross(thd, txd, a1);
    cross(th, txdd, a2);
    for (int i = 0; i < 3; ++i) {
        v[i] = wr[i];
        wd[i] = k.c * (a1[i] + a2[i]) - k.b * txdd[i];
    }
    cross(wd, r, v_dot);
}

SwayMotion::NodeValues SwayMotion::eval_node(double s, double c, double tau) const noexcept {
    Vec3 th, thd, thdd;
    motion_at(s, c, tau, th, thd, thdd);
    NodeValues v;
    double vv[3], vd[3];
    remainder(th, thd, &thdd, v.n.data(), vv, vd);
    for (int i = 0; i < 3; ++i) {
        v.y[i] = 0.0;
        v.y[3 + i] = vv[i];
        v.dy[i] = 0.0;
        v.dy[3 + i] = vd[i];
    }
    if (random_) {  // the random part's first-order cumulative and its rate: quartics in τ
        const Array6 val =
            lin_[0] + tau * (lin_[1] + tau * (lin_[2] + tau * (lin_[3] + tau * lin_[4])));
        const Array6 der =
            lin_[1] + tau * (2.0 * lin_[2] + tau * (3.0 * lin_[3] + (4.0 * tau) * lin_[4]));
        v.y += val;
        v.dy += der * inv_h_sample_;
    }
    return v;
}

Array6 SwayMotion::remainder_at(double s, double c, double tau) const noexcept {
    Vec3 th, thd, thdd;
    motion_at(s, c, tau, th, thd, thdd);
    Array6 n;
    remainder(th, thd, nullptr, n.data(), nullptr, nullptr);
    return n;
}

void SwayMotion::start_at_zero() noexcept {
    // the motion is one smooth piece per random sample interval (one piece without a random
    // part): its quadrature never reaches across a jump of θ̈_r
    piece_intervals_ = random_ ? m_sample_ / m_coarse_ : kMaxCoarse;  // >= 3: 4-node rules
    ahead_first_ = 0;
    ahead_[0] = eval_node(0.0, 1.0, 0.0);
    ahead_count_ = 1;
    v_0_ = ahead_[0].y;  // the telescoped parts' values at t = 0 (zero but for rounding)
    y1_.setZero();
    dy1_ = ahead_[0].n + ahead_[0].dy;
    node_in_piece_ = 0;
    sample_start_ = 0;
    j_ = m_coarse_;  // the first next() opens interval 0
}

void SwayMotion::node_ahead() noexcept {
    // node k + ahead_count_ (k: the current interval's start, at tick n_)
    const int d = ahead_count_;
    double s = s_, c = c_;
    for (int i = 0; i < d; ++i) {  // ω H at a time (at most 3)
        const double s1 = s * cos_node_ + c * sin_node_;
        c = c * cos_node_ - s * sin_node_;
        s = s1;
    }
    const double tau =
        static_cast<double>(n_ + static_cast<long>(d) * m_coarse_ - sample_start_) / m_sample_;
    ahead(d) = eval_node(s, c, tau);
    ++ahead_count_;
}

void SwayMotion::start_coarse_interval() noexcept {
    y0_ = y1_;
    dy0_ = dy1_;
    if (random_ && node_in_piece_ == piece_intervals_) start_sample_piece();
    const bool four_nodes = piece_intervals_ >= 3;
    const int need = four_nodes && node_in_piece_ < 2 ? 4 - node_in_piece_ : 2;
    while (ahead_count_ < need) node_ahead();
    const double hc = h_coarse_s_;
    const NodeValues& next_node = ahead(1);
    const Array6& n0 = ahead(0).n;
    const Array6& n1 = next_node.n;
    Array6 inc;
    if (!four_nodes) {  // a piece of one or two intervals: 3-point Gauss–Legendre inside
        const double tau0 = static_cast<double>(n_ - sample_start_) / m_sample_;
        const double dtau = static_cast<double>(m_coarse_) / m_sample_;
        inc.setZero();
        for (int q = 0; q < 3; ++q) {
            const double sq = s_ * gl_cos_[q] + c_ * gl_sin_[q];
            const double cq = c_ * gl_cos_[q] - s_ * gl_sin_[q];
            inc += (kGaussWeight[q] * hc) * remainder_at(sq, cq, tau0 + kGaussNode[q] * dtau);
        }
    } else if (node_in_piece_ == 0) {  // the cubic of the piece's nodes 0..3 over [0, 1]
        inc = (hc / 24.0) * (9.0 * n0 + 19.0 * n1 - 5.0 * ahead(2).n + ahead(3).n);
    } else if (node_in_piece_ == 1) {  // ... over [1, 2]
        inc = (hc / 24.0) * (13.0 * n0 + 13.0 * n1 - n_prev_[1] - ahead(2).n);
    } else {  // Adams–Moulton: the nodes k − 2 .. k + 1 of the piece
        inc = (hc / 24.0) * (9.0 * n1 + 19.0 * n0 - 5.0 * n_prev_[1] + n_prev_[0]);
    }
    for (int i = 0; i < 6; ++i) neumaier_add(cum_[i], cum_c_[i], inc[i]);
    y1_ = (cum_ + cum_c_) + (next_node.y - v_0_);
    dy1_ = n1 + next_node.dy;
    start_cubic();
    n_prev_[0] = n_prev_[1];
    n_prev_[1] = n0;
    ahead_first_ = (ahead_first_ + 1) & 3;
    --ahead_count_;
    ++node_in_piece_;
    j_ = 0;
}

void SwayMotion::start_sample_piece() noexcept {
    // A new sample interval starts at this node: θ and θ̇ go on, θ̈_r jumps (the cubic of the
    // new piece). Of the node's values only the derivative of the telescoped accelerometer
    // parts depends on θ̈ — linearly: [θ̈_r × r]' and v̇ = ẇ × r, ẇ = C θ × (θ × θ̈) − B θ × θ̈ + (no
    // θ̈) — so the node is corrected by the jump instead of evaluated again.
    const double ih2 = inv_h_sample_ * inv_h_sample_;
    const Vec3 thdd_end = (2.0 * rc_[2] + 6.0 * rc_[3]) * ih2;  // θ̈_r of the old piece at τ = 1
    NodeValues boundary = ahead(0);
    add_sample_integral();
    draw_sample();
    sample_start_ = n_;
    const Vec3 jump = 2.0 * rc_[2] * ih2 - thdd_end;  // the new piece at τ = 0
    Vec3 th = Vec3::Zero(), thd;
    if (harmonic_) harmonic_state(s_, c_, th, thd);
    th += rc_[0];
    const So3Coeffs k = so3_coeffs(th.squaredNorm());
    const Vec3 txj = th.cross(jump);
    const Vec3 wd_jump = k.c * th.cross(txj) - k.b * txj;
    boundary.dy.tail<3>() += (jump.cross(p_.lever_arm_m) + wd_jump.cross(p_.lever_arm_m)).array();
    node_in_piece_ = 0;
    ahead_first_ = 0;
    ahead_[0] = boundary;
    ahead_count_ = 1;
    dy0_ = boundary.n + boundary.dy;
}

void SwayMotion::start_cubic() noexcept {
    // The cubic Hermite of (y0, ẏ0, y1, ẏ1) over the interval, in powers of the tick j = 0..M:
    //   P(j) = y0 + a1 j + a2 j² + a3 j³,  a1 = ẏ0 T1,
    //   a2 = (3(y1 − y0) − H(2ẏ0 + ẏ1))/M²,  a3 = (2(y0 − y1) + H(ẏ0 + ẏ1))/M³,
    // walked by its forward differences (three additions per channel and tick; their rounding
    // restarts from the exact node values every interval).
    const double m = static_cast<double>(m_coarse_);
    const double hc = h_coarse_s_;
    const Array6 a1 = dy0_ * t1_s_;
    const Array6 a2 = (3.0 * (y1_ - y0_) - hc * (2.0 * dy0_ + dy1_)) / (m * m);
    const Array6 a3 = (2.0 * (y0_ - y1_) + hc * (dy0_ + dy1_)) / (m * m * m);
    poly_ = y0_;
    diff1_ = (a1 + a2) + a3;
    diff2_ = 2.0 * a2 + 6.0 * a3;
    diff3_ = 6.0 * a3;
}

void SwayMotion::add_sample_integral() noexcept {
    // ∫ θ_r over the sample interval that ends now: H_s (c0 + c1/2 + c2/3 + c3/4)
    const Vec3 add = h_sample_s_ * (rc_[0] + rc_[1] / 2.0 + rc_[2] / 3.0 + rc_[3] / 4.0);
    for (int i = 0; i < 3; ++i) neumaier_add(r_int_[i], r_int_c_[i], add[i]);
}

const Array6& SwayMotion::next() noexcept {
    if (j_ == m_coarse_) start_coarse_interval();
    ++n_;
    ++j_;
    poly_ += diff1_;  // the interval's cubic at tick j (start_cubic)
    diff1_ += diff2_;
    diff2_ += diff3_;
    if (!harmonic_ || !(p_.frequency_hz > 0.0)) {
        out_ = poly_;
        if (harmonic_) out_ += time_s() * lin_t_;  // f = 0: a constant tilt
        return out_;
    }
    advance_cos_sin(c_, s_, cos_step_, sin_step_, resync_in_, kResync, f_t1_, n_);
    const double s = s_, cm1 = c_ - 1.0;
    out_ = poly_ + (s * lin_s_ + cm1 * lin_c_);  // then the harmonic first-order part
    return out_;
}

Vec3 SwayMotion::random_theta() const noexcept {
    if (!random_) return Vec3::Zero();
    Vec3 th, thd, thdd;
    random_state(static_cast<double>(n_ - sample_start_) / m_sample_, th, thd, thdd);
    return th;
}

Vec3 SwayMotion::random_theta_rate() const noexcept {
    if (!random_) return Vec3::Zero();
    Vec3 th, thd, thdd;
    random_state(static_cast<double>(n_ - sample_start_) / m_sample_, th, thd, thdd);
    return thd;
}

Vec3 SwayMotion::theta() const noexcept {
    Vec3 th = Vec3::Zero(), thd = Vec3::Zero();
    if (harmonic_) harmonic_state(s_, c_, th, thd);
    return th + random_theta();
}

Vec3 SwayMotion::theta_rate() const noexcept {
    Vec3 th = Vec3::Zero(), thd = Vec3::Zero();
    if (harmonic_) harmonic_state(s_, c_, th, thd);
    return thd + random_theta_rate();
}

Vec3 SwayMotion::relative_rate() const noexcept {
    const Vec3 th = theta();
    const Vec3 thd = theta_rate();
    const So3Coeffs k = so3_coeffs(th.squaredNorm());
    const Vec3 txd = th.cross(thd);
    return thd - k.b * txd + k.c * th.cross(txd);  // J_r(θ) θ̇
}

Quat SwayMotion::attitude() const { return q_0_1m_ * from_rotation_vector(theta()); }

Vec3 SwayMotion::sensor_offset_0() const {
    const Vec3 th = theta();
    const So3Coeffs k = so3_coeffs(th.squaredNorm());
    const Vec3& r = p_.lever_arm_m;
    const Vec3 txr = th.cross(r);
    return to_base(q_0_1m_, Vec3(k.a * txr + k.b * th.cross(txr)));  // C_0_1m (R(θ) − I) r
}

Vec3 SwayMotion::sensor_velocity_0() const {
    return to_base(attitude(), Vec3(relative_rate().cross(p_.lever_arm_m)));
}

namespace {
/// M_ij = ⟨θ_i θ_j⟩, N_ij = ⟨θ_i θ̇_j⟩ of the harmonic part.
void second_moments(const SwayParams& p, Eigen::Matrix3d& m, Eigen::Matrix3d& n, double& w) {
    w = kTwoPi * p.frequency_hz;
    const Vec3& a = p.amplitude_rad;
    const Vec3& ph = p.phase_rad;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            if (p.frequency_hz > 0.0) {
                m(i, j) = 0.5 * a[i] * a[j] * std::cos(ph[i] - ph[j]);
                n(i, j) = 0.5 * a[i] * a[j] * w * std::sin(ph[i] - ph[j]);
            } else {
                m(i, j) = a[i] * std::sin(ph[i]) * a[j] * std::sin(ph[j]);
                n(i, j) = 0.0;
            }
        }
    }
}
/// K = ⟨θ × θ̇⟩ from N.
Vec3 cross_mean(const Eigen::Matrix3d& n) {
    return {n(1, 2) - n(2, 1), n(2, 0) - n(0, 2), n(0, 1) - n(1, 0)};
}
}  // namespace

Vec3 coning_mean_rate(const SwayParams& p) {
    Eigen::Matrix3d m, n;
    double w;
    second_moments(p, m, n, w);
    return -0.5 * cross_mean(n);
}

Vec3 sway_mean_rate(const SwayParams& p, const Vec3& omega_1_static) {
    Eigen::Matrix3d m, n;
    double w;
    second_moments(p, m, n, w);
    const Eigen::Matrix3d mt = m - m.trace() * Eigen::Matrix3d::Identity();
    return -0.5 * cross_mean(n) + 0.5 * mt * omega_1_static;
}

Vec3 lever_arm_mean_force(const SwayParams& p, const Vec3& f_1_static, const Vec3& omega_1_static) {
    Eigen::Matrix3d m, n;
    double w;
    second_moments(p, m, n, w);
    const Eigen::Matrix3d mt = m - m.trace() * Eigen::Matrix3d::Identity();
    const Vec3& r = p.lever_arm_m;
    Vec3 out = mt * (w * w * r + 0.5 * f_1_static);
    if (omega_1_static.squaredNorm() > 0.0) {
        const Eigen::Matrix3d e = Eigen::Matrix3d::Identity();
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                out -= 2.0 * n(i, j) *
                       (Vec3(e.col(i)).cross(omega_1_static)).cross(Vec3(e.col(j)).cross(r));
        out -= omega_1_static.cross(cross_mean(n).cross(r));
    }
    return out;
}

}  // namespace sinsalign
