#include "sinsalign/estimator/methods/i0kf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sinsalign/core/numerics.hpp"
#include "sinsalign/estimator/methods/i0.hpp"
#include "sinsalign/estimator/methods/kalman.hpp"

namespace sinsalign {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
/// The wind hypotheses of the vertical channel: PSD of a white angle noise, rad²·s.
constexpr double kWindPsd[I0KfAlignment::kHypotheses] = {0.0, 1e-12, 1e-10, 1e-9, 1e-8, 1e-7, 1e-6};
constexpr int kIterations = 8;  ///< Gauss–Newton iterations (fixed work)

Eigen::Matrix3d skew(const Vec3& v) {
    Eigen::Matrix3d m;
    m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
    return m;
}

/// The (x1, x2) block of a DC-free second-order model whose RMS (of x2) is amplitude/(ω0 √2):
/// kalman's disturbance model (make_kalman_triad_model), its states 2 and 3.
void dc_free_pair(double dt_s, double amplitude, double f_hz, double zeta, Eigen::Matrix2d& phi,
                  Eigen::Matrix2d& q, Eigen::Matrix2d& p0) {
    const KalmanTriadModel m =
        make_kalman_triad_model(dt_s, 0.0, 0.0, amplitude, f_hz, zeta, 1.0, 1.0);
    phi = m.phi.block<2, 2>(2, 2);
    q = m.q.block<2, 2>(2, 2);
    p0 = m.p0.block<2, 2>(2, 2);
}

/// Solves H x = g for a symmetric positive (semi)definite H with a Jacobi scaling (the nine
/// parameters differ by fifteen orders of magnitude).
template <int N>
Eigen::Matrix<double, N, 1> scaled_solve(const Eigen::Matrix<double, N, N>& h,
                                         const Eigen::Matrix<double, N, 1>& g) {
    Eigen::Matrix<double, N, 1> d;
    for (int i = 0; i < N; ++i) d[i] = h(i, i) > 0.0 ? 1.0 / std::sqrt(h(i, i)) : 1.0;
    const Eigen::Matrix<double, N, N> hs = d.asDiagonal() * h * d.asDiagonal();
    return d.asDiagonal() * hs.ldlt().solve(d.asDiagonal() * g);
}

}  // namespace

I0KfAlignment::I0KfAlignment(const AlignmentConfig& c, const Site& site)
    : site_(site),
      t1_s_(c.timing.sample_period_s),
      step_period_s_(c.timing.step_period_s),
      ratio_(kStepsPerUpdate * std::max(1, c.timing.ratio())) {
    const I0KfDesign& d = c.i0kf;
    noise_g_ = std::max(c.kalman.gyro_arw_radprs, c.kalman.gyro_arw_floor_radprs);
    noise_a_ = std::max(c.kalman.accel_vrw_mpsprs, c.kalman.accel_vrw_floor_mpsprs);
    quantum_a_ = c.pulses.accel_mps;
    quantum_g_ = c.pulses.gyro_rad;
    const double w_sw = kTwoPi * d.sway_frequency_hz;
    const double dt = t1_s_ * ratio_;
    dc_free_pair(dt, d.disturbance_accel_mps2, d.disturbance_min_frequency_hz,
                 d.disturbance_damping, phi_d_[0], q_d_[0], p0_d_[0]);
    dc_free_pair(dt, d.sway_velocity_mps * w_sw, d.sway_frequency_hz, 0.5, phi_d_[1], q_d_[1],
                 p0_d_[1]);
    const double f_v[2] = {0.2, 2.0};  // the vertical channel's sway: 0.2 and 2 Hz
    for (int k = 0; k < 2; ++k)
        dc_free_pair(dt, d.sway_angle_rad * kTwoPi * f_v[k], f_v[k], 0.5, phi_v_[k], q_v_[k],
                     p0_v_[k]);
    // the vertical channel's frame is fixed at the first check (every 10 s from 20 s) where the
    // velocity solution has settled, at the latest at reference_s or half the record
    candidate_step_ = std::max(1L, step_at(20.0, dt));
    candidate_every_ = std::max(1L, step_at(10.0, dt));
    latest_step_ = std::max(1L, step_at(std::max(d.reference_s, 0.5 * c.timing.duration_s), dt));
    lever_known_ = c.lever_arm_known;
    lever_prior_m_ = c.lever_arm_known ? c.lever_arm_m : Vec3::Zero();
    lever_sigma_m_ = c.lever_arm_known ? d.lever_arm_known_m : d.lever_arm_prior_m;
    const double w = 1.0 / (lever_sigma_m_ * lever_sigma_m_);
    n_.block<3, 3>(15, 15) += w * Eigen::Matrix3d::Identity();
    r_.segment<3>(15) += w * lever_prior_m_;
    c_ += w * lever_prior_m_.squaredNorm();
    p_.block<3, 3>(0, 0) = 100.0 * Eigen::Matrix3d::Identity();  // δv: the start's offsets
    for (int k = 0; k < 6; ++k) p_.block<2, 2>(6 + 2 * k, 6 + 2 * k) = p0_d_[k / 3];
}

inline void I0KfAlignment::after_tick(const Array6& delta, const Ib0Track& track) noexcept {
    ++ticks_;
    f_sum_1_ += delta.tail<3>().matrix();
    pose_ = track.pose;
    // the boxcar sums of V_ib0 and Q over the step from the track's segment sums: each flushed
    // segment whole, the open one's part at the step's end (and taken off the next step's)
    if (track.flushes != seen_flushes_) {
        seen_flushes_ = track.flushes;
        box_v_ += track.last_sum.v;
        box_q_ += track.last_sum.q;
    }
    if (ticks_ % ratio_ == 0) end_step(track);
}

void I0KfAlignment::increment(const Array6& delta) noexcept {
    // coning and sculling as i0 (core/numerics.hpp)
    track_.advance(delta.head<3>().matrix(), delta.tail<3>().matrix());
    after_tick(delta, track_);
}

void I0KfAlignment::increment_with_ib0(const Array6& delta, const Ib0Track& track) noexcept {
    after_tick(delta, track);
}

void I0KfAlignment::end_step(const Ib0Track& track) noexcept {
    const Ib0Track::Sums open = track.open_sums();
    box_v_ += open.v;
    box_q_ += open.q;
    q_now_ = pose_.attitude();
    t_step();
    box_v_ = -open.v;
    box_q_ = -open.q;
}

void I0KfAlignment::step_integrals() noexcept {
    // M = ∫ Q dt and K = ∫ [f̄×] M dt over the step by the trapezoid of its end values (Q turns
    // by at most the sway's 1e-4 rad in a step: the rest is below 1e-9 of them), and the step's
    // mean of Q [ω×]: Σ Q [Δθ×] telescopes to Q(end) − Q(start) to second order in Δθ.
    const double t = t1_s_ * ratio_;
    const Eigen::Matrix3d q_end = q_now_.toRotationMatrix();
    const Eigen::Matrix3d m_start = m_, k_start = k_;
    m_ += (0.5 * t) * (q_start_ + q_end);
    const Vec3 f_bar =
        (0.5 * (q_start_ + q_end)) * (f_sum_1_ / (static_cast<double>(ticks_) * t1_s_));
    const Eigen::Matrix3d m_mid = 0.5 * (m_start + m_);
    for (int j = 0; j < 3; ++j) k_.col(j) += t * f_bar.cross(m_mid.col(j));
    box_m_ = m_mid;
    box_k_ = 0.5 * (k_start + k_);
    box_l_ = (q_end - q_start_) / t;
    q_start_ = q_end;
}

void I0KfAlignment::t_step() noexcept {
    ++steps_;
    step_integrals();
    const double inv = 1.0 / ratio_;
    const double t_mid = (static_cast<double>(ticks_) - 0.5 * (ratio_ - 1)) * t1_s_;
    const Vec3 vb = box_v_ * inv;
    const Vec3 vi = gravity_integral_i0(site_, t_mid);
    Eigen::Matrix<double, 3, kParams + 1> y = Eigen::Matrix<double, 3, kParams + 1>::Zero();
    y.col(0) = vb;
    for (int j = 0; j < 3; ++j) y.block<1, 3>(j, 1 + 3 * j) = vi.transpose();
    y.block<3, 3>(0, 10) = box_m_;
    y.block<3, 3>(0, 13) = -box_k_;
    y.block<3, 3>(0, 16) = box_l_;
    velocity_update(y);
    // Welford's running means and co-moment of the (V_ib0, V_i0) pairs
    const double inv_n = 1.0 / static_cast<double>(steps_);
    const Vec3 d_b = vb - mean_b_;
    mean_b_ += d_b * inv_n;
    mean_i_ += (vi - mean_i_) * inv_n;
    comoment_ += d_b * (vi - mean_i_).transpose();
    if (vertical_) vertical_update();
    if (!vertical_ && steps_ >= candidate_step_) try_start_vertical();
}

Vec3 I0KfAlignment::gravity_ib0() const noexcept {
    // gravity's direction in ib0 now (the running mean of the specific force), magnitude g
    const Vec3 f = q_now_ * f_sum_1_;
    return f.norm() > 0.0 ? Vec3(f * (site_.g_mps2 / f.norm())) : Vec3(0.0, site_.g_mps2, 0.0);
}

void I0KfAlignment::propagate_velocity_states(const Eigen::Matrix3d& fx) noexcept {
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    const double t = t1_s_ * ratio_;
    const double g2 = noise_g_ * noise_g_;
    Mat6 q6;  // Van Loan in closed form for δv' = −[f×]ψ + w_a, ψ' = w_g
    q6.block<3, 3>(0, 0) = noise_a_ * noise_a_ * t * Eigen::Matrix3d::Identity() +
                           g2 * t * t * t / 3.0 * fx * fx.transpose();
    q6.block<3, 3>(0, 3) = -g2 * t * t / 2.0 * fx;
    q6.block<3, 3>(3, 0) = q6.block<3, 3>(0, 3).transpose();
    q6.block<3, 3>(3, 3) = g2 * t * Eigen::Matrix3d::Identity();
    // phi6 = [I −t[f×]; 0 I] ([f×] has a zero diagonal): its products by their non-zero terms
    const Eigen::Matrix3d nt = -t * fx;
    const auto phi_rows = [&nt](auto&& x) {  // x ← phi6 x, a block of six rows
        for (Eigen::Index j = 0; j < x.cols(); ++j) {
            const double x3 = x(3, j), x4 = x(4, j), x5 = x(5, j);
            x(0, j) = (x(0, j) + nt(0, 1) * x4) + nt(0, 2) * x5;
            x(1, j) = (x(1, j) + nt(1, 0) * x3) + nt(1, 2) * x5;
            x(2, j) = (x(2, j) + nt(2, 0) * x3) + nt(2, 1) * x4;
        }
    };
    Mat6 a = p_.block<6, 6>(0, 0);
    phi_rows(a);
    for (int i = 0; i < 6; ++i) {  // a ← a phi6ᵀ
        const double x3 = a(i, 3), x4 = a(i, 4), x5 = a(i, 5);
        a(i, 0) = a(i, 0) + (x4 * nt(0, 1) + x5 * nt(0, 2));
        a(i, 1) = a(i, 1) + (x3 * nt(1, 0) + x5 * nt(1, 2));
        a(i, 2) = a(i, 2) + (x3 * nt(2, 0) + x4 * nt(2, 1));
    }
    p_.block<6, 6>(0, 0) = a + q6;
    phi_rows(p_.block<6, 12>(0, 6));
    phi_rows(s_.topRows<6>());
}

void I0KfAlignment::propagate_disturbances() noexcept {
    // the DC-free pairs: P's blocks k, l ← Φ_k P_kl Φ_lᵀ on and above the diagonal (the rest their
    // mirror), their rows of P's first six columns and of S
    for (int k = 0; k < 6; ++k) {
        const Eigen::Matrix2d& pk = phi_d_[k / 3];
        const Eigen::Matrix<double, 6, 2> bk = p_.block<6, 2>(0, 6 + 2 * k);
        p_.block<6, 2>(0, 6 + 2 * k) = bk * pk.transpose();
        for (int l = k; l < 6; ++l)
            p_.block<2, 2>(6 + 2 * k, 6 + 2 * l) =
                pk * p_.block<2, 2>(6 + 2 * k, 6 + 2 * l) * phi_d_[l / 3].transpose();
        p_.block<2, 2>(6 + 2 * k, 6 + 2 * k) += q_d_[k / 3];
        s_.middleRows<2>(6 + 2 * k) = (pk * s_.middleRows<2>(6 + 2 * k)).eval();
    }
    for (int k = 0; k < 6; ++k)
        for (int l = 0; l < k; ++l)
            p_.block<2, 2>(6 + 2 * k, 6 + 2 * l) = p_.block<2, 2>(6 + 2 * l, 6 + 2 * k).transpose();
    p_.block<12, 6>(6, 0) = p_.block<6, 12>(0, 6).transpose();
}

void I0KfAlignment::velocity_update(const Eigen::Matrix<double, 3, kParams + 1>& y) noexcept {
    if (steps_ > 1) {
        propagate_velocity_states(skew(gravity_ib0()));
        propagate_disturbances();
    }
    // H: δv_i + x2 of (3) on axis i + x2 of the sway residual on axis i
    Eigen::Matrix<double, kNoise, 3> ph;
    Eigen::Matrix<double, 3, kParams + 1> nu;
    for (int i = 0; i < 3; ++i) {
        ph.col(i) = p_.col(i) + p_.col(7 + 2 * i) + p_.col(13 + 2 * i);
        nu.row(i) = y.row(i) - (s_.row(i) + s_.row(7 + 2 * i) + s_.row(13 + 2 * i));
    }
    Eigen::Matrix3d sk;
    for (int i = 0; i < 3; ++i) sk.row(i) = ph.row(i) + ph.row(7 + 2 * i) + ph.row(13 + 2 * i);
    sk += (quantum_a_ * quantum_a_ / 12.0) * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d sk_inv = sk.inverse();
    const Eigen::Matrix<double, kNoise, 3> gain = ph.lazyProduct(sk_inv);
    s_.noalias() += gain.lazyProduct(nu);
    // P − K (P Hᵀ)ᵀ on and above the diagonal, mirrored (exactly symmetric)
    for (int j = 0; j < kNoise; ++j)
        for (int i = 0; i <= j; ++i)
            p_(j, i) = p_(i, j) -=
                (gain(i, 0) * ph(j, 0) + gain(i, 1) * ph(j, 1)) + gain(i, 2) * ph(j, 2);
    accumulate_normal_equations(nu, sk_inv);
}

void I0KfAlignment::accumulate_normal_equations(const Eigen::Matrix<double, 3, kParams + 1>& nu,
                                                const Eigen::Matrix3d& sk_inv) noexcept {
    // N + νᵀ S⁻¹ ν on and above the diagonal only (normal_matrix() fills the rest), r, c
    const Eigen::Matrix<double, 3, kParams + 1> w = sk_inv.lazyProduct(nu);
    for (int j = 0; j < kParams; ++j)
        for (int i = 0; i <= j; ++i)
            n_(i, j) += (nu(0, 1 + i) * w(0, 1 + j) + nu(1, 1 + i) * w(1, 1 + j)) +
                        nu(2, 1 + i) * w(2, 1 + j);
    r_.noalias() += nu.rightCols<kParams>().transpose().lazyProduct(w.col(0));
    c_ += nu.col(0).dot(w.col(0));
}

Eigen::Matrix<double, I0KfAlignment::kParams, I0KfAlignment::kParams> I0KfAlignment::normal_matrix()
    const noexcept {
    return n_.selfadjointView<Eigen::Upper>();
}

Quat I0KfAlignment::attitude_at(const I0KfSolution& s, const Quat& q, const Eigen::Matrix3d& m,
                                double t_s, const Vec3& tilt) const noexcept {
    const Quat q_i0_ib0(Eigen::Matrix3d(s.c.transpose()));
    const Vec3 psi = m * s.eps_1() + tilt;  // the computed frame's drift (+ noise) error, ib0
    const Quat q_i0_3t = from_rotation_vector(site_.omega_3 * t_s);
    return (q_i0_3t.conjugate() * q_i0_ib0 * from_rotation_vector(-psi) * q).normalized();
}

void I0KfAlignment::try_start_vertical() noexcept {
    const I0KfSolution s = solve_velocity();
    bool settled = false;
    if (have_candidate_) {  // the turn between this solution and the last, ib0 axes
        const Vec3 d = rotation_vector(Quat(Eigen::Matrix3d(s.c * candidate_.c.transpose())));
        const Vec3 up = s.c.col(1);
        const double vertical = d.dot(up);
        settled = (d - vertical * up).norm() < 1e-4 && std::abs(vertical) < 3e-3;
    }
    if (settled || steps_ >= latest_step_) {
        start_vertical(s);
        return;
    }
    candidate_ = s;
    have_candidate_ = true;
    candidate_step_ += candidate_every_;
}

void I0KfAlignment::start_vertical(const I0KfSolution& s) noexcept {
    start_step_ = steps_;
    t_r_ = time_s();
    q_r_ = q_now_;
    m_r_ = m_;
    q_e_r_ = attitude_at(s, q_r_, m_r_, t_r_);
    const Quat q_i0_3r = from_rotation_vector(site_.omega_3 * t_r_);
    c_r_ = (q_i0_3r.conjugate() * Quat(Eigen::Matrix3d(s.c.transpose()))).toRotationMatrix();
    const double t = t1_s_ * ratio_;
    for (int h = 0; h < kHypotheses; ++h) {
        Vertical& v = vert_[static_cast<std::size_t>(h)];
        v = Vertical{};
        v.p(0, 0) = 1.0;
        v.p.block<2, 2>(1, 1) = p0_v_[0];
        v.p.block<2, 2>(3, 3) = p0_v_[1];
        v.r_white = quantum_g_ * quantum_g_ / 12.0 + kWindPsd[h] / t;
    }
    vertical_ = true;
}

void I0KfAlignment::vertical_update() noexcept {
    const double t = t1_s_ * ratio_;
    const double t_mid = (static_cast<double>(ticks_) - 0.5 * (ratio_ - 1)) * t1_s_;
    const Quat q_bar = Quat(Eigen::Vector4d(box_q_ / ratio_)).normalized();
    const Quat g = from_rotation_vector(-(t_mid - t_r_) * site_.omega_3);
    Quat qz = g * q_e_r_ * (q_r_.conjugate() * q_bar) * q_e_r_.conjugate();
    if (qz.w() < 0.0) qz.coeffs() = -qz.coeffs();
    const Eigen::Matrix3d gm = g.toRotationMatrix();
    Eigen::Matrix<double, 1, 7> y;
    y[0] = 2.0 * qz.y();
    y.segment<3>(1) = gm.row(1) - Eigen::RowVector3d(0.0, 1.0, 0.0);
    y.segment<3>(4) = gm.row(1) * c_r_ * (box_m_ - m_r_);
    // phi = diag(1, Φ_0.2Hz, Φ_2Hz) and q: their products as the sums of their non-zero terms
    // in the dense products' order, the same numbers (the zero terms add nothing)
    const Eigen::Matrix2d& fa = phi_v_[0];
    const Eigen::Matrix2d& fb = phi_v_[1];
    const double q0 = noise_g_ * noise_g_ * t;
    const auto phi_rows = [&fa, &fb](auto& x) {  // x ← phi x
        for (Eigen::Index j = 0; j < x.cols(); ++j) {
            const double x1 = x(1, j), x2 = x(2, j), x3 = x(3, j), x4 = x(4, j);
            x(1, j) = fa(0, 0) * x1 + fa(0, 1) * x2;
            x(2, j) = fa(1, 0) * x1 + fa(1, 1) * x2;
            x(3, j) = fb(0, 0) * x3 + fb(0, 1) * x4;
            x(4, j) = fb(1, 0) * x3 + fb(1, 1) * x4;
        }
    };
    const bool first = steps_ == start_step_ + 1;
    for (Vertical& v : vert_) {
        if (!first) {
            phi_rows(v.p);
            for (int i = 0; i < 5; ++i) {  // p ← p phiᵀ + q
                const double x1 = v.p(i, 1), x2 = v.p(i, 2), x3 = v.p(i, 3), x4 = v.p(i, 4);
                v.p(i, 1) = x1 * fa(0, 0) + x2 * fa(0, 1);
                v.p(i, 2) = x1 * fa(1, 0) + x2 * fa(1, 1);
                v.p(i, 3) = x3 * fb(0, 0) + x4 * fb(0, 1);
                v.p(i, 4) = x3 * fb(1, 0) + x4 * fb(1, 1);
            }
            v.p(0, 0) += q0;
            v.p.block<2, 2>(1, 1) += q_v_[0];
            v.p.block<2, 2>(3, 3) += q_v_[1];
            phi_rows(v.s);
        }
        const Eigen::Matrix<double, 5, 1> ph = v.p.col(0) + v.p.col(2) + v.p.col(4);
        const double sk = ph[0] + ph[2] + ph[4] + v.r_white;
        const Eigen::Matrix<double, 1, 7> nu = y - (v.s.row(0) + v.s.row(2) + v.s.row(4));
        v.s.noalias() += (ph / sk) * nu;
        v.p.noalias() -= (ph / sk) * ph.transpose();
        v.n.noalias() += nu.tail<6>().transpose() * nu.tail<6>() / sk;
        v.r += nu.tail<6>().transpose() * (nu[0] / sk);
        v.c += nu[0] * nu[0] / sk;
        v.logdet += std::log(sk);
    }
}

I0KfSolution I0KfAlignment::start_solution() const noexcept {
    I0KfSolution s;
    s.c = steps_ >= 3 ? wahba_rotation(comoment_) : Eigen::Matrix3d::Identity();
    s.lever_arm_m = lever_prior_m_;
    return s;
}

Vec3 I0KfAlignment::vertical_offset(const I0KfSolution& s, double frozen_up) const noexcept {
    const Quat a = attitude_at(s, q_r_, m_r_, t_r_);
    Vec3 phi0 = rotation_vector(q_e_r_ * a.conjugate());
    if (std::isfinite(frozen_up)) phi0.y() = frozen_up;
    return phi0;
}

namespace {
/// One Gauss–Newton step's parameters applied to a solution: δ (turn of C), Δa, ε_N, ε_U, r.
I0KfSolution applied(const I0KfSolution& s, const Eigen::Matrix<double, 9, 1>& d) {
    I0KfSolution o = s;
    o.c = from_rotation_vector(d.head<3>()).toRotationMatrix() * s.c;
    o.delta_a_up_mps2 += d[3];
    o.eps_north_radps += d[4];
    o.eps_up_radps += d[5];
    o.lever_arm_m += d.tail<3>();
    return o;
}
}  // namespace

double I0KfAlignment::solve_with(I0KfSolution& s, const Vertical* v,
                                 double frozen_up) const noexcept {
    using Vec9 = Eigen::Matrix<double, 9, 1>;
    using Vec18 = Eigen::Matrix<double, kParams, 1>;
    Eigen::Matrix<double, 9, 9> h;
    Vec18 x;
    Vec6 p;
    const Eigen::Matrix<double, kParams, kParams> n = normal_matrix();
    for (int it = 0; it <= kIterations; ++it) {
        const Vec3 up = s.c.col(1), north = s.c.col(0);
        x = parameters(s);
        Eigen::Matrix<double, kParams, 9> j = Eigen::Matrix<double, kParams, 9>::Zero();
        for (int i = 0; i < 3; ++i) {
            const Eigen::Matrix3d dc = skew(Vec3::Unit(i)) * s.c;
            for (int r = 0; r < 3; ++r) j.block<3, 1>(3 * r, i) = dc.row(r).transpose();
            j.block<3, 1>(9, i) = s.delta_a_up_mps2 * dc.col(1);
            j.block<3, 1>(12, i) = s.eps_north_radps * dc.col(0) + s.eps_up_radps * dc.col(1);
        }
        j.block<3, 1>(9, 3) = up;
        j.block<3, 1>(12, 4) = north;
        j.block<3, 1>(12, 5) = up;
        j.block<3, 3>(15, 6) = Eigen::Matrix3d::Identity();
        const Eigen::Matrix<double, kParams, 9> nj = n * j;
        h = j.transpose() * nj;
        Vec9 g = j.transpose() * (n * x - r_);
        if (v != nullptr) {
            p << vertical_offset(s, frozen_up), x.segment<3>(12);
            Eigen::Matrix<double, 6, 9> jp = Eigen::Matrix<double, 6, 9>::Zero();
            jp.bottomRows<3>() = j.middleRows<3>(12);
            const double steps[6] = {1e-7, 1e-7, 1e-7, 0.0, 1e-10, 1e-10};
            for (int i : {0, 1, 2, 4, 5}) {
                Vec9 e = Vec9::Zero();
                e[i] = steps[i];
                jp.block<3, 1>(0, i) = (vertical_offset(applied(s, e), frozen_up) -
                                        vertical_offset(applied(s, -e), frozen_up)) /
                                       (2.0 * steps[i]);
            }
            h += jp.transpose() * v->n * jp;
            g += jp.transpose() * (v->n * p - v->r);
        }
        if (it == kIterations) break;
        s = applied(s, -scaled_solve<9>(h, g));
    }
    s.hessian = h;
    double cost = x.dot(n * x) - 2.0 * r_.dot(x) + c_;
    if (v != nullptr) cost += p.dot(v->n * p) - 2.0 * v->r.dot(p) + v->c;
    s.cost = cost;
    return cost;
}

I0KfSolution I0KfAlignment::solve_velocity() const noexcept {
    I0KfSolution s = start_solution();
    solve_with(s, nullptr, std::numeric_limits<double>::quiet_NaN());
    return s;
}

I0KfSolution I0KfAlignment::solve() const noexcept {
    const I0KfSolution sv = solve_velocity();
    if (!vertical_ || steps_ <= start_step_ + 2) return sv;
    // the vertical channel carries the up drift only: E'’s azimuth is the velocity channel's
    const Vec3 phi0 = vertical_offset(sv, std::numeric_limits<double>::quiet_NaN());
    if (std::abs(phi0.x()) > 3e-3 || std::abs(phi0.z()) > 3e-3 || std::abs(phi0.y()) > 0.2)
        return sv;  // E' was fixed from a start the record has since overturned: unusable
    I0KfSolution best = sv;
    double best_score = std::numeric_limits<double>::infinity();
    for (int h = 0; h < kHypotheses; ++h) {
        I0KfSolution s = sv;
        const Vertical& v = vert_[static_cast<std::size_t>(h)];
        const double score = solve_with(s, &v, phi0.y()) + v.logdet;
        if (score < best_score) {
            best_score = score;
            best = s;
            best.hypothesis = h;
        }
    }
    return best;
}

double I0KfAlignment::wind_psd() const noexcept {
    const int h = solve().hypothesis;
    return h < 0 ? -1.0 : kWindPsd[h];
}

Eigen::Matrix<double, I0KfAlignment::kParams, 1> I0KfAlignment::parameters(
    const I0KfSolution& s) noexcept {
    Eigen::Matrix<double, kParams, 1> x;
    for (int j = 0; j < 3; ++j) x.segment<3>(3 * j) = s.c.row(j).transpose();
    x.segment<3>(9) = s.delta_a_up_mps2 * s.c.col(1);
    x.segment<3>(12) = s.eps_1();
    x.segment<3>(15) = s.lever_arm_m;
    return x;
}

Vec3 I0KfAlignment::tilt_estimate(const I0KfSolution& s) const noexcept {
    // the noise states' estimate given the constants: ẑ(x) = s_0 − S x (the two-stage filter)
    return s_.block<3, 1>(3, 0) - s_.block<3, kParams>(3, 1) * parameters(s);
}

Quat I0KfAlignment::hand_over_attitude(const I0KfSolution& s) const noexcept {
    return hand_over_attitude(s, tilt_estimate(s));
}

Quat I0KfAlignment::hand_over_attitude(const I0KfSolution& s, const Vec3& tilt) const noexcept {
    const Quat q_3_1 = attitude_at(s, pose_.attitude(), m_, time_s(), tilt);
    return (site_.q_3_0.conjugate() * q_3_1).normalized();
}

Eigen::Matrix3d I0KfAlignment::tilt_covariance(const I0KfSolution& s) const noexcept {
    // the tilt's own uncertainty given the constants (P_ψψ) through the hand-over's angles; the
    // constants' part is in the Jacobian of estimate() (ψ̂ depends on them)
    const Vec3 tilt = tilt_estimate(s);
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i) {
        const Vec3 e = 1e-7 * Vec3::Unit(i);
        Vec3 d = body_angles(hand_over_attitude(s, tilt + e)) -
                 body_angles(hand_over_attitude(s, tilt - e));
        d[1] = wrap_pi(d[1]);
        r.col(i) = d / 2e-7;
    }
    return r * p_.block<3, 3>(3, 3) * r.transpose();
}

MethodEstimate I0KfAlignment::estimate() const noexcept {
    MethodEstimate m;
    if (steps_ < 3) return m;
    const I0KfSolution s = solve();
    using Vec9 = Eigen::Matrix<double, 9, 1>;
    const auto outputs = [&](const I0KfSolution& x) {
        Eigen::Matrix<double, 6, 1> o;
        o << body_angles(hand_over_attitude(x)), x.eps_north_radps, x.eps_up_radps,
            x.delta_a_up_mps2;
        return o;
    };
    const Eigen::Matrix<double, 6, 1> o = outputs(s);
    m.alpha_rad = o.head<3>();
    m.eps3_radps = o.segment<2>(3);
    m.delta_ay0_mps2 = o[5];
    Eigen::Matrix<double, 6, 9> j;
    const double steps[9] = {1e-7, 1e-7, 1e-7, 1e-6, 1e-10, 1e-10, 1e-3, 1e-3, 1e-3};
    for (int i = 0; i < 9; ++i) {
        Vec9 e = Vec9::Zero();
        e[i] = steps[i];
        Eigen::Matrix<double, 6, 1> d = outputs(applied(s, e)) - outputs(applied(s, -e));
        d[1] = wrap_pi(d[1]);
        j.col(i) = d / (2.0 * steps[i]);
    }
    Eigen::Matrix<double, 9, 9> cov = Eigen::Matrix<double, 9, 9>::Zero();
    for (int i = 0; i < 9; ++i) cov.col(i) = scaled_solve<9>(s.hessian, Vec9::Unit(i));
    m.covariance = j * cov * j.transpose();
    m.covariance.topLeftCorner<3, 3>() += tilt_covariance(s);
    m.has_covariance = m.covariance.allFinite() && m.alpha_rad.allFinite();
    return m;
}

}  // namespace sinsalign
