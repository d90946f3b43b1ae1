#!/usr/bin/python3
"""Plots of a Monte Carlo campaign (sinsalign montecarlo ... --plot DIR).

usage: plot_montecarlo.py RUNS.csv SUMMARY.json OUTDIR [--format png|pdf|svg] [--title NAME]
Writes OUTDIR/histograms.FMT (each error of the filter as counts of runs, the analytic
solution's as an outline, the predicted normal density, the predicted and the sample mean ± 3σ)
and OUTDIR/scatter.FMT (pairs of errors with the 1σ, 2σ and 3σ ellipses of the sample
covariance and the predicted ± 3σ box). PNG at 300 dpi.
Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib for /usr/bin/python3).
"""
import csv
import math

import numpy as np

import plot_common

ERRORS = [
    ("alpha_x_arcmin", "tilt about x1 error (α_x), arcmin"),
    ("alpha_y_arcmin", "azimuth error (α_y), arcmin"),
    ("alpha_z_arcmin", "inclination error (α_z), arcmin"),
    ("eps3_x_degph", "north drift estimate error (ε_x3), °/h"),
    ("eps3_y_degph", "vertical drift estimate error (ε_y3), °/h"),
    ("delta_ay0_mps2", "vertical accelerometer error estimate (Δa_y0), m/s²"),
]
# histogram panels: the plain name as title, the unit on the axis
SHORT = {
    "alpha_x_arcmin": ("tilt about x1 (α_x)", "estimate − truth, arcmin"),
    "alpha_y_arcmin": ("azimuth (α_y)", "estimate − truth, arcmin"),
    "alpha_z_arcmin": ("inclination (α_z)", "estimate − truth, arcmin"),
    "eps3_x_degph": ("north gyro drift (ε_x3)", "estimate − truth, °/h"),
    "eps3_y_degph": ("vertical gyro drift (ε_y3)", "estimate − truth, °/h"),
    "delta_ay0_mps2": ("vertical accelerometer error (Δa_y0)", "estimate − truth, m/s²"),
}
PAIRS = [
    ("alpha_x_arcmin", "alpha_z_arcmin"),
    ("eps3_x_degph", "eps3_y_degph"),
    ("alpha_y_arcmin", "eps3_x_degph"),
    ("alpha_y_arcmin", "delta_ay0_mps2"),
]


def load(csv_path):
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit("plot_montecarlo.py: %s has no runs" % csv_path)
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def ellipse(mean, cov, k, n=200):
    """Points of the k-sigma ellipse {x: (x − m)ᵀ C⁻¹ (x − m) = k²} of a 2×2 covariance."""
    w, v = np.linalg.eigh(cov)
    w = np.maximum(w, 0.0)
    a = np.linspace(0.0, 2.0 * math.pi, n)
    circle = np.vstack([np.cos(a), np.sin(a)])
    pts = v @ (k * np.sqrt(w)[:, None] * circle)
    return mean[0] + pts[0], mean[1] + pts[1]


def main():
    args = plot_common.parse_arguments(__doc__, "runs_csv", "summary_json", "outdir")
    import matplotlib.pyplot as plt

    runs = load(args.runs_csv)
    summary = plot_common.load_json(args.summary_json)
    pred_mean = summary["predicted_mean"]
    pred_std = summary["predicted_std"]
    sample = summary["errors"]
    n = summary["runs"]
    label = dict(ERRORS)

    fig, axes = plt.subplots(2, 3, figsize=(9.0, 6.0))
    for ax, (name, text) in zip(axes.flat, ERRORS):
        v = runs[name]
        va = runs["analytic_" + name]
        lo, hi = min(v.min(), va.min()), max(v.max(), va.max())
        mu, sd = pred_mean[name], pred_std[name]
        if sd > 0:
            lo, hi = min(lo, mu - 3.5 * sd), max(hi, mu + 3.5 * sd)
        if hi <= lo:
            lo, hi = lo - 0.5 * max(abs(lo), 1e-12), hi + 0.5 * max(abs(hi), 1e-12)
        bins = np.linspace(lo, hi, max(10, min(60, int(2 * math.sqrt(len(v))))))
        ax.hist(v, bins=bins, color="C0", alpha=0.6, label="filter")
        ax.hist(va, bins=bins, histtype="step", color="k", lw=0.9, label="analytic solution")
        if sd > 0:
            x = np.linspace(lo, hi, 400)
            width = bins[1] - bins[0]
            pdf = len(v) * width * np.exp(-0.5 * ((x - mu) / sd) ** 2) / (sd * math.sqrt(2 * math.pi))
            ax.plot(x, pdf, color="C3", lw=1.1, label="predicted normal density")
            for s in (-3, 3):
                ax.axvline(mu + s * sd, color="C3", ls="--", lw=0.9,
                           label="predicted mean ± 3σ" if s < 0 else None)
        m, s_ = sample[name]["mean"], sample[name]["std"]
        for s in (-3, 3):
            ax.axvline(m + s * s_, color="C0", ls=":", lw=1.1, label="sample mean ± 3σ" if s < 0 else None)
        ratio = summary["std_ratio"][name]
        head, unit = SHORT[name]
        ax.set_title(head if ratio is None else "%s\nsample σ / predicted σ = %.3f" % (head, ratio))
        ax.set_xlabel(unit)
        ax.set_ylabel("runs (count)")
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
    h, lab = axes.flat[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=5, frameon=False)
    fig.suptitle(plot_common.titled(args.title, "Monte Carlo errors (estimate − truth), %d runs, seed %s"
                                    % (n, summary["seed"])))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    plot_common.save(fig, args.outdir, "histograms", args.format)

    fig, axes = plt.subplots(2, 2, figsize=(7.5, 6.6))
    for ax, (a, b) in zip(axes.flat, PAIRS):
        x, y = runs[a], runs[b]
        ax.plot(x, y, ".", ms=2.5, color="C0", alpha=0.6, label="runs (filter)")
        if len(x) >= 3:
            mean = np.array([x.mean(), y.mean()])
            cov = np.cov(np.vstack([x, y]))
            for k, ls in ((1, "-"), (2, "--"), (3, ":")):
                ex, ey = ellipse(mean, cov, k)
                ax.plot(ex, ey, color="k", ls=ls, lw=0.9, label=f"sample covariance, {k}σ")
        mu_a, sd_a, mu_b, sd_b = pred_mean[a], pred_std[a], pred_mean[b], pred_std[b]
        if sd_a > 0 and sd_b > 0:
            xs = [mu_a - 3 * sd_a, mu_a + 3 * sd_a, mu_a + 3 * sd_a, mu_a - 3 * sd_a, mu_a - 3 * sd_a]
            ys = [mu_b - 3 * sd_b, mu_b - 3 * sd_b, mu_b + 3 * sd_b, mu_b + 3 * sd_b, mu_b - 3 * sd_b]
            ax.plot(xs, ys, ls="--", color="C3", lw=0.9, label="predicted ± 3σ per axis")
        ax.set_xlabel(label[a])
        ax.set_ylabel(label[b])
        ax.ticklabel_format(style="sci", scilimits=(-3, 4))
    h, lab = axes.flat[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=3, frameon=False)
    fig.suptitle(plot_common.titled(args.title, "Monte Carlo error pairs, %d runs: sample covariance "
                                    "ellipses and the prediction" % n))
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    plot_common.save(fig, args.outdir, "scatter", args.format)


if __name__ == "__main__":
    main()
