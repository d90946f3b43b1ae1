#!/usr/bin/python3
"""Convergence plots of an alignment: every estimate against the analytic solution and the truth.

usage: plot_convergence.py HISTORY.csv RESULT.json OUTDIR [--format png|pdf|svg] [--title NAME]
Writes OUTDIR/convergence.FMT (the estimates over time) and OUTDIR/error_vs_analytic.FMT
(distance of the smoothed estimate and of the running mean from the analytic solution, on a log
scale, with the accuracy targets). PNG at 300 dpi.
"""
import csv

import numpy as np

import plot_common

# column, plain name, symbol and unit, analytic value, truth value, accuracy target
NAMES = [
    ("alpha_x_arcmin", "tilt about x1", "α_x, arcmin", ("analytic", "beta_arcmin", 0),
     ("truth", "alpha0_arcmin", 0), 0.02),
    ("alpha_y_arcmin", "azimuth", "α_y, arcmin", ("analytic", "beta_arcmin", 1),
     ("truth", "alpha0_arcmin", 1), 0.05),
    ("alpha_z_arcmin", "inclination", "α_z, arcmin", ("analytic", "beta_arcmin", 2),
     ("truth", "alpha0_arcmin", 2), 0.02),
    ("eps3_x_degph", "north gyro drift", "ε_x3, °/h", ("analytic", "eps3_degph", 0),
     ("truth", "eps3_sigma_degph", 0), 0.001),
    ("eps3_y_degph", "vertical gyro drift", "ε_y3, °/h", ("analytic", "eps3_degph", 1),
     ("truth", "eps3_sigma_degph", 1), 0.001),
    ("delta_ay0_mps2", "vertical accelerometer error", "Δa_y0, m/s²",
     ("analytic", "delta_ay0_mps2", None), ("truth", "delta_a0_sigma_mps2", 1), 1e-5),
]


def pick(result, spec):
    section, key, idx = spec
    part = result.get(section)
    if not part or key not in part:
        return None
    v = part[key]
    return v if idx is None else v[idx]


def converged_range(values, an, tol):
    """A y-range around the converged part: the values given, the analytic one, at least 8 targets."""
    pts = [v for v in values if np.isfinite(v)] + [an]
    lo, hi = min(pts), max(pts)
    span = max(hi - lo, 8.0 * tol)
    mid = 0.5 * (lo + hi)
    return mid - 0.65 * span, mid + 0.65 * span


def envelope(t, v, bins=120):
    """The range (min, max) of v over about `bins` consecutive stretches: the fast oscillation of
    the raw estimate drawn as a band, light in any file format."""
    if t.size <= 2 * bins:
        return t, v, v
    k = int(np.ceil(t.size / bins))
    n = (t.size // k) * k
    tt = t[:n].reshape(-1, k).mean(axis=1)
    vv = v[:n].reshape(-1, k)
    return tt, vv.min(axis=1), vv.max(axis=1)


def main():
    args = plot_common.parse_arguments(__doc__, "history", "result", "outdir")
    import matplotlib.pyplot as plt

    with open(args.history) as f:
        rows = list(csv.DictReader(f))
    result = plot_common.load_json(args.result)
    if not rows:
        raise SystemExit(f"plot_convergence.py: {args.history} has no rows")
    t = np.array([float(r["t_s"]) for r in rows])
    obs = np.array([r["observing"] == "1" for r in rows])
    t_obs = t[obs]
    t0, t1 = (t_obs[0], t_obs[-1]) if t_obs.size else (t[0], t[-1])
    late = obs & (t >= t0 + 0.5 * (t1 - t0))  # the converged half of the observing time

    fig, axes = plt.subplots(3, 2, figsize=(7.5, 7.2), sharex=True)
    fig2, axes2 = plt.subplots(3, 2, figsize=(7.5, 7.2), sharex=True)
    for k, (col, name, sym, an_spec, tr_spec, tol) in enumerate(NAMES):
        ax = axes[k % 3][k // 3]
        ax2 = axes2[k % 3][k // 3]
        raw = np.array([float(r[col]) for r in rows])
        sm = np.array([float(r[col + "_smoothed"]) for r in rows])
        mean = np.array([float(r[col + "_mean"]) for r in rows])
        an = pick(result, an_spec)
        tr = pick(result, tr_spec)
        nz = obs & (mean != 0.0)
        env_t, env_lo, env_hi = envelope(t[obs], raw[obs])
        ax.fill_between(env_t, env_lo, env_hi, color="0.82", lw=0, label="observer estimate (its range)")
        ax.plot(t[obs], sm[obs], lw=1.0, color="C0", label="smoothed estimate")
        ax.plot(t[nz], mean[nz], lw=1.4, color="C3", label="running mean (averaging window)")
        if an is not None:
            ax.axhline(an, color="k", ls="--", lw=0.9, label="analytic solution (accuracy limit)")
            lo, hi = converged_range(list(sm[late]) + list(mean[nz]), an, tol)
            if tr is not None:
                if lo - 2 * (hi - lo) <= tr <= hi + 2 * (hi - lo):
                    lo, hi = min(lo, tr - 0.1 * (hi - lo)), max(hi, tr + 0.1 * (hi - lo))
                else:
                    ax.text(0.02, 0.04, f"truth {tr:.6g}, outside this range", transform=ax.transAxes,
                            fontsize=6.5, color="C2")
            ax.set_ylim(lo, hi)
        if tr is not None:
            ax.axhline(tr, color="C2", ls=":", lw=1.2, label="truth")
        ax.set_title(f"{name} ({sym.split(',')[0]})")
        ax.set_ylabel(sym)
        ax.ticklabel_format(axis="y", useOffset=False, style="plain")

        if an is not None:
            err = np.abs(sm[obs] - an)
            errm = np.abs(mean[nz] - an)
            ax2.semilogy(t[obs], np.maximum(err, 1e-12), lw=0.8, color="C0",
                         label="smoothed estimate − analytic")
            if errm.size:
                ax2.semilogy(t[nz], np.maximum(errm, 1e-12), lw=1.4, color="C3",
                             label="running mean − analytic")
            ax2.axhline(tol, color="r", ls="--", lw=0.9, label="accuracy target")
            settled = np.abs(sm[late] - an)
            floor = min([v for v in list(settled) + list(errm) + [tol] if v > 0] or [tol])
            top = max(np.max(err[t_obs >= t0 + 0.1 * (t1 - t0)]) if err.size else tol, tol)
            ax2.set_ylim(max(floor / 5.0, 1e-12), top * 3.0)
        ax2.set_title(f"{name} ({sym.split(',')[0]})")
        ax2.set_ylabel("|estimate − analytic|, " + sym.split(", ")[1])
        ax2.grid(True, which="major", alpha=0.3)
    for ax in list(axes[2]) + list(axes2[2]):
        ax.set_xlabel("time, s")
    h, lab = axes[0][0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=3, frameon=False)
    h, lab = axes2[0][0].get_legend_handles_labels()
    fig2.legend(h, lab, loc="lower center", ncol=3, frameon=False)
    fig.suptitle(plot_common.titled(args.title, "convergence of the alignment estimates"))
    fig2.suptitle(plot_common.titled(args.title, "distance of the estimates from the analytic solution"))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig2.tight_layout(rect=(0, 0.05, 1, 1))
    plot_common.save(fig, args.outdir, "convergence", args.format)
    plot_common.save(fig2, args.outdir, "error_vs_analytic", args.format)


if __name__ == "__main__":
    main()
