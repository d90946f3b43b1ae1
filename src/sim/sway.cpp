#include "sinsalign/sim/sway.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sinsalign/core/numerics.hpp"

namespace sinsalign {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;

void require(bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("SwayMotion: " + what);
}
bool finite(const Vec3& v) { return v.allFinite(); }

/// A = sinφ/φ, B = (1 − cosφ)/φ², C = (φ − sinφ)/φ³ of φ² = p2; series below φ = 1e-2 (the first
/// term left out is below 1e-22 there).
inline void so3_coeffs(double p2, double& a, double& b, double& c) noexcept {
    if (p2 < 1e-4) {
        a = 1.0 - p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0)));
        b = 0.5 * (1.0 - p2 / 12.0 * (1.0 - p2 / 30.0 * (1.0 - p2 / 56.0 * (1.0 - p2 / 90.0))));
        c = (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0 * (1.0 - p2 / 110.0)))) / 6.0;
    } else {
        const double phi = std::sqrt(p2);
        const double s = std::sin(phi);
        const double h = std::sin(0.5 * phi);
        a = s / phi;
        b = 2.0 * h * h / p2;
        c = (phi - s) / (p2 * phi);
    }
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
    if (random_) {
        require(std::isfinite(p.random_frequency_hz) && p.random_frequency_hz > 0.0 &&
                    std::isfinite(p.random_damping) && p.random_damping > 0.0,
                "a random sway needs random_frequency_hz > 0 and random_damping > 0");
        const double wn = kTwoPi * p.random_frequency_hz;
        disc_ = discretize_second_order(wn, p.random_damping, t1_s);
        const double l00 = std::sqrt(std::max(0.0, disc_.q(0, 0)));
        const double l10 = l00 > 0.0 ? disc_.q(1, 0) / l00 : 0.0;
        const double l11 = std::sqrt(std::max(0.0, disc_.q(1, 1) - l10 * l10));
        chol_ << l00, 0.0, l10, l11;
        for (int i = 0; i < 3; ++i) {  // stationary start: θ ~ N(0, σ²), θ̇ ~ N(0, ω_n² σ²)
            const double s = p.random_rms_rad[i];
            if (!(s > 0.0)) continue;
            const double n1 = rng_.normal();
            const double n2 = rng_.normal();
            xr_[i] = s * n1;
            vr_[i] = s * wn * n2;
        }
    }
    // Gauss–Legendre nodes on [0, 1] and the tick's end
    const double g = 0.5 * std::sqrt(0.6);
    const double c[4] = {0.5 - g, 0.5, 0.5 + g, 1.0};
    weights_[0] = weights_[2] = 5.0 / 18.0;
    weights_[1] = 8.0 / 18.0;
    for (int k = 0; k < 4; ++k) {
        const double s = c[k];
        Node& nd = nodes_[k];
        const double d = kTwoPi * (f_t1_ * s);
        nd.cos_d = std::cos(d);
        nd.sin_d = std::sin(d);
        nd.h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        nd.h10 = s * (1.0 - s) * (1.0 - s) * t1_s;
        nd.h01 = s * s * (3.0 - 2.0 * s);
        nd.h11 = s * s * (s - 1.0) * t1_s;
        nd.d00 = 6.0 * s * (s - 1.0) / t1_s;
        nd.d10 = (1.0 - s) * (1.0 - 3.0 * s);
        nd.d01 = -nd.d00;
        nd.d11 = s * (3.0 * s - 2.0);
    }
    // θ(0), θ̇(0), ω_rel(0)
    for (int i = 0; i < 3; ++i) {
        const double ph = p.phase_rad[i];
        theta_[i] = p.amplitude_rad[i] * std::sin(ph) + xr_[i];
        theta_rate_[i] = p.amplitude_rad[i] * omega_ * std::cos(ph) + vr_[i];
    }
    Vec3 gy, ac;
    eval(theta_, theta_rate_, gy, ac, omega_rel_);
    omega_rel_0_ = omega_rel_;
}

void SwayMotion::eval(const Vec3& th, const Vec3& thd, Vec3& gyro, Vec3& accel,
                      Vec3& omega_rel) const noexcept {
    double a, b, c;
    so3_coeffs(th.squaredNorm(), a, b, c);
    const Vec3 txd = th.cross(thd);
    omega_rel = thd - b * txd + c * th.cross(txd);  // J_r(θ) θ̇
    const Vec3 txo = th.cross(omega_1n_);
    const Vec3 d_omega = -a * txo + b * th.cross(txo);  // R(θ)ᵀ Ω_1n − Ω_1n
    const Vec3 txa = th.cross(a_1n_);
    const Vec3 d_a = -a * txa + b * th.cross(txa);  // R(θ)ᵀ a_1n − a_1n
    const Vec3 wxr = omega_rel.cross(p_.lever_arm_m);
    gyro = d_omega + omega_rel;
    accel = d_a + omega_rel.cross(wxr) + 2.0 * (omega_1n_ + d_omega).cross(wxr);
}

const Array6& SwayMotion::next() noexcept {
    // harmonic phase at the tick's start, reduced to a fraction of a cycle first
    double sb[3] = {0, 0, 0}, cb[3] = {0, 0, 0};
    if (harmonic_) {
        const double cyc = f_t1_ * static_cast<double>(n_);
        const double frac = cyc - std::floor(cyc);
        for (int i = 0; i < 3; ++i) {
            const double beta = kTwoPi * frac + p_.phase_rad[i];
            sb[i] = std::sin(beta);
            cb[i] = std::cos(beta);
        }
    }
    // random part: the exact transition over the tick
    Vec3 x0 = xr_, v0 = vr_;
    if (random_) {
        for (int i = 0; i < 3; ++i) {
            const double s = p_.random_rms_rad[i];
            if (!(s > 0.0)) continue;
            const double n1 = rng_.normal();
            const double n2 = rng_.normal();
            const double x =
                disc_.phi(0, 0) * x0[i] + disc_.phi(0, 1) * v0[i] + s * chol_(0, 0) * n1;
            const double v = disc_.phi(1, 0) * x0[i] + disc_.phi(1, 1) * v0[i] +
                             s * (chol_(1, 0) * n1 + chol_(1, 1) * n2);
            xr_[i] = x;
            vr_[i] = v;
        }
    }
    Vec3 th, thd, gy, ac, w;
    Array6 quad = Array6::Zero();
    for (int k = 0; k < 4; ++k) {
        const Node& nd = nodes_[k];
        for (int i = 0; i < 3; ++i) {
            const double sn = sb[i] * nd.cos_d + cb[i] * nd.sin_d;  // sin(β + ω c T1)
            const double cs = cb[i] * nd.cos_d - sb[i] * nd.sin_d;
            th[i] = p_.amplitude_rad[i] * sn;
            thd[i] = p_.amplitude_rad[i] * omega_ * cs;
        }
        if (random_) {
            th += nd.h00 * x0 + nd.h10 * v0 + nd.h01 * xr_ + nd.h11 * vr_;
            thd += nd.d00 * x0 + nd.d10 * v0 + nd.d01 * xr_ + nd.d11 * vr_;
        }
        eval(th, thd, gy, ac, w);
        if (k < 3) {
            const double wt = weights_[k] * t1_s_;
            quad.head<3>() += wt * gy.array();
            quad.tail<3>() += wt * ac.array();
        }
    }
    theta_ = th;
    theta_rate_ = thd;
    omega_rel_ = w;
    ++n_;
    for (int i = 0; i < 6; ++i) neumaier_add(sum_[i], comp_[i], quad[i]);
    out_ = sum_ + comp_;
    // ∫ ω̇_rel × r dt, telescoped
    out_.tail<3>() += (omega_rel_ - omega_rel_0_).cross(p_.lever_arm_m).array();
    return out_;
}

Quat SwayMotion::attitude() const { return q_0_1m_ * from_rotation_vector(theta_); }

Vec3 SwayMotion::sensor_offset_0() const {
    double a, b, c;
    so3_coeffs(theta_.squaredNorm(), a, b, c);
    const Vec3& r = p_.lever_arm_m;
    const Vec3 txr = theta_.cross(r);
    return to_base(q_0_1m_, Vec3(a * txr + b * theta_.cross(txr)));  // C_0_1m (R(θ) − I) r
}

Vec3 SwayMotion::sensor_velocity_0() const {
    return to_base(attitude(), Vec3(omega_rel_.cross(p_.lever_arm_m)));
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
