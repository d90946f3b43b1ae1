#!/usr/bin/env python3
"""Convergence plots of an alignment: every estimate against the analytic limit and the truth.

usage: plot_convergence.py HISTORY.csv RESULT.json OUTDIR
Writes OUTDIR/convergence.png (estimates over time) and OUTDIR/error_vs_analytic.png
(|smoothed estimate - analytic| on a log scale with the accuracy targets of issue 4).
"""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

NAMES = [
    ("alpha_x_arcmin", "α̂_x(0), arcmin", ("analytic", "beta_arcmin", 0), ("truth", "alpha0_arcmin", 0), 0.02),
    ("alpha_y_arcmin", "α̂_y(0), arcmin", ("analytic", "beta_arcmin", 1), ("truth", "alpha0_arcmin", 1), 0.05),
    ("alpha_z_arcmin", "α̂_z(0), arcmin", ("analytic", "beta_arcmin", 2), ("truth", "alpha0_arcmin", 2), 0.02),
    ("eps3_x_degph", "ε̂_x3, °/h", ("analytic", "eps3_degph", 0), ("truth", "eps3_sigma_degph", 0), 0.001),
    ("eps3_y_degph", "ε̂_y3, °/h", ("analytic", "eps3_degph", 1), ("truth", "eps3_sigma_degph", 1), 0.001),
    ("delta_ay0_mps2", "Δâ_y0, m/s²", ("analytic", "delta_ay0_mps2", None), ("truth", "delta_a0_sigma_mps2", 1), 1e-5),
]


def pick(result, spec):
    section, key, idx = spec
    v = result[section][key]
    return v if idx is None else v[idx]


def main():
    hist_path, result_path, outdir = sys.argv[1:4]
    with open(hist_path) as f:
        rows = list(csv.DictReader(f))
    with open(result_path) as f:
        result = json.load(f)
    t = np.array([float(r["t_s"]) for r in rows])
    obs = np.array([r["observing"] == "1" for r in rows])
    fig, axes = plt.subplots(3, 2, figsize=(13, 11), sharex=True)
    fig2, axes2 = plt.subplots(3, 2, figsize=(13, 11), sharex=True)
    for k, (col, label, an_spec, tr_spec, tol) in enumerate(NAMES):
        ax = axes[k % 3][k // 3]
        ax2 = axes2[k % 3][k // 3]
        raw = np.array([float(r[col]) for r in rows])
        sm = np.array([float(r[col + "_smoothed"]) for r in rows])
        mean = np.array([float(r[col + "_mean"]) for r in rows])
        an = pick(result, an_spec)
        tr = pick(result, tr_spec)
        m = obs
        ax.plot(t[m], raw[m], lw=0.5, color="0.6", label="observer (39)")
        ax.plot(t[m], sm[m], lw=1.2, color="C0", label="smoothed (40)")
        nz = m & (mean != 0.0)
        ax.plot(t[nz], mean[nz], lw=1.5, color="C3", label="running mean (42)")
        ax.axhline(an, color="k", ls="--", lw=1, label="analytic (section 3)")
        ax.axhline(tr, color="C2", ls=":", lw=1.2, label="truth")
        span = max(abs(an - tr) * 3, 20 * tol)
        ax.set_ylim(an - span, an + span)
        ax.set_title(label)
        ax.grid(True, alpha=0.3)
        err = np.abs(sm[m] - an)
        ax2.semilogy(t[m], np.maximum(err, 1e-12), lw=0.8, label="|smoothed − analytic|")
        errm = np.abs(mean[nz] - an)
        ax2.semilogy(t[nz], np.maximum(errm, 1e-12), lw=1.5, color="C3", label="|mean − analytic|")
        ax2.axhline(tol, color="r", ls="--", lw=1, label="target (issue 4)")
        ax2.set_title(label + ": distance from the analytic limit")
        ax2.grid(True, which="both", alpha=0.3)
    for ax in list(axes[2]) + list(axes2[2]):
        ax.set_xlabel("t, s")
    axes[0][0].legend(fontsize=8, loc="upper right")
    axes2[0][0].legend(fontsize=8, loc="upper right")
    fig.suptitle("Luenberger alignment: convergence of the estimates")
    fig2.suptitle("Distance of the estimates from the analytic solution")
    fig.tight_layout()
    fig2.tight_layout()
    fig.savefig(f"{outdir}/convergence.png", dpi=110)
    fig2.savefig(f"{outdir}/error_vs_analytic.png", dpi=110)


if __name__ == "__main__":
    main()
