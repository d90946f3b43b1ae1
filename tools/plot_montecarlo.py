#!/usr/bin/env python3
"""Plots of a Monte Carlo campaign (sinsalign montecarlo ... --plot DIR).

usage: plot_montecarlo.py RUNS.csv SUMMARY.json OUTDIR
Writes OUTDIR/histograms.png (each error of the filter, the analytic solution's as an outline,
the linearized prediction's normal density and its mean +/- 3 sigma) and OUTDIR/scatter.png
(pairs of errors with the predicted +/- 3 sigma box and the sample's).
Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib for /usr/bin/python3).
"""
import csv
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ERRORS = [
    ("alpha_x_arcmin", "α̂_x − α_x, arcmin"),
    ("alpha_y_arcmin", "α̂_y − α_y, arcmin"),
    ("alpha_z_arcmin", "α̂_z − α_z, arcmin"),
    ("eps3_x_degph", "ε̂_x3 − ε_x3^Σ, °/h"),
    ("eps3_y_degph", "ε̂_y3 − ε_y3^Σ, °/h"),
    ("delta_ay0_mps2", "Δâ_y0 − Δa_y0^Σ, m/s²"),
]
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


def main():
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    csv_path, json_path, outdir = sys.argv[1:4]
    runs = load(csv_path)
    with open(json_path) as f:
        summary = json.load(f)
    pred_mean = summary["predicted_mean"]
    pred_std = summary["predicted_std"]
    sample = summary["errors"]
    n = summary["runs"]

    fig, axes = plt.subplots(2, 3, figsize=(15, 8.5))
    for ax, (name, label) in zip(axes.flat, ERRORS):
        v = runs[name]
        va = runs["analytic_" + name]
        lo, hi = min(v.min(), va.min()), max(v.max(), va.max())
        mu, sd = pred_mean[name], pred_std[name]
        if sd > 0:
            lo, hi = min(lo, mu - 3.5 * sd), max(hi, mu + 3.5 * sd)
        if hi <= lo:
            lo, hi = lo - 0.5 * max(abs(lo), 1e-12), hi + 0.5 * max(abs(hi), 1e-12)
        bins = np.linspace(lo, hi, max(10, min(60, int(2 * math.sqrt(len(v))))))
        ax.hist(v, bins=bins, color="C0", alpha=0.6, label="filter (44)–(45)")
        ax.hist(va, bins=bins, histtype="step", color="k", lw=1.0, label="analytic (17)–(27)")
        if sd > 0:
            x = np.linspace(lo, hi, 400)
            width = bins[1] - bins[0]
            pdf = len(v) * width * np.exp(-0.5 * ((x - mu) / sd) ** 2) / (sd * math.sqrt(2 * math.pi))
            ax.plot(x, pdf, color="C3", lw=1.2, label="predicted N(μ, σ²)")
            for s in (-3, 3):
                ax.axvline(mu + s * sd, color="C3", ls="--", lw=1.0)
        m, s_ = sample[name]["mean"], sample[name]["std"]
        for s in (-3, 3):
            ax.axvline(m + s * s_, color="C0", ls=":", lw=1.2)
        ratio = summary["std_ratio"][name]
        title = label if ratio is None else "%s\nsample/predicted σ = %.3f" % (label, ratio)
        ax.set_title(title, fontsize=10)
        ax.ticklabel_format(axis="x", style="sci", scilimits=(-3, 4))
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=8, loc="upper left")
    fig.suptitle("Monte Carlo: %d runs, seed %s — dashed: predicted mean ± 3σ, dotted: sample ± 3σ"
                 % (n, summary["seed"]))
    fig.tight_layout()
    fig.savefig(outdir + "/histograms.png", dpi=110)

    fig, axes = plt.subplots(2, 2, figsize=(12, 10))
    for ax, (a, b) in zip(axes.flat, PAIRS):
        ax.plot(runs[a], runs[b], ".", ms=3, color="C0", alpha=0.6, label="filter")
        for (mu_a, sd_a, mu_b, sd_b, style, color, lab) in (
            (pred_mean[a], pred_std[a], pred_mean[b], pred_std[b], "--", "C3", "predicted ±3σ"),
            (sample[a]["mean"], sample[a]["std"], sample[b]["mean"], sample[b]["std"], ":", "C0",
             "sample ±3σ"),
        ):
            xs = [mu_a - 3 * sd_a, mu_a + 3 * sd_a, mu_a + 3 * sd_a, mu_a - 3 * sd_a, mu_a - 3 * sd_a]
            ys = [mu_b - 3 * sd_b, mu_b - 3 * sd_b, mu_b + 3 * sd_b, mu_b + 3 * sd_b, mu_b - 3 * sd_b]
            ax.plot(xs, ys, ls=style, color=color, lw=1.2, label=lab)
        ax.set_xlabel(dict(ERRORS)[a])
        ax.set_ylabel(dict(ERRORS)[b])
        ax.ticklabel_format(style="sci", scilimits=(-3, 4))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Monte Carlo: %d runs — error pairs with ±3σ bounds" % n)
    fig.tight_layout()
    fig.savefig(outdir + "/scatter.png", dpi=110)


if __name__ == "__main__":
    main()
