#!/usr/bin/env python3
"""Plots of a parameter sweep (sinsalign sweep ... --plot DIR).

usage: plot_sweep.py SWEEP.csv SWEEP.json OUTDIR [--format png|pdf|svg] [--title NAME]
One swept key: OUTDIR/sweep.FMT (png at 300 dpi), each of the six errors against the key (single runs: the
filter's error and the analytic one; campaigns: the filter's mean with +/- 1 std bars).
Two or more keys: OUTDIR/sweep_heatmap.FMT, a heat map of each error (single runs) or of its
std (campaigns) over the first two keys (further keys at their first value).
Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib for /usr/bin/python3).
"""
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_common  # noqa: E402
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


def number(text):
    try:
        return float(text)
    except ValueError:
        return text


def main(argv):
    args = plot_common.parse_arguments(__doc__, "csv_path", "json_path", "out", argv=argv[1:])
    csv_path, out = args.csv_path, args.out
    doc = plot_common.load_json(args.json_path)
    with open(csv_path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    keys = doc["keys"]
    campaign = "runs" in doc
    os.makedirs(out, exist_ok=True)
    if not rows:
        print("plot_sweep.py: no points", file=sys.stderr)
        return 1
    title = (args.title or os.path.basename(doc.get("scenario_file", ""))) + (
        f", {doc['runs']} runs per point" if campaign else ", one run per point")
    if doc.get("partial"):
        title += " (partial)"
    if len(keys) == 1:
        k = keys[0]
        x = np.array([number(r[k]) for r in rows], dtype=float)
        order = np.argsort(x)
        fig, axes = plt.subplots(2, 3, figsize=(13, 7))
        for ax, (name, label) in zip(axes.flat, ERRORS):
            if campaign:
                m = np.array([float(r[name + "_mean"]) for r in rows])
                s = np.array([float(r[name + "_std"]) for r in rows])
                ax.errorbar(x[order], m[order], yerr=s[order], marker="o", capsize=3,
                            label="filter mean ± std")
            else:
                ax.plot(x[order], np.array([float(r[name]) for r in rows])[order], "o-",
                        label="filter")
                ax.plot(x[order], np.array([float(r["analytic_" + name]) for r in rows])[order],
                        "s--", label="analytic")
            ax.set_xlabel(k)
            ax.set_ylabel(label)
            ax.grid(True, alpha=0.3)
        axes.flat[0].legend(fontsize=8)
        fig.suptitle(title)
        fig.tight_layout()
        plot_common.save(fig, out, "sweep", args.format)
        return 0
    kx, ky = keys[0], keys[1]
    first_rest = {k: rows[0][k] for k in keys[2:]}
    sel = [r for r in rows if all(r[k] == v for k, v in first_rest.items())]
    xs = sorted({float(r[kx]) for r in sel})
    ys = sorted({float(r[ky]) for r in sel})
    fig, axes = plt.subplots(2, 3, figsize=(14, 8))
    for ax, (name, label) in zip(axes.flat, ERRORS):
        grid = np.full((len(ys), len(xs)), np.nan)
        col = name + "_std" if campaign else name
        for r in sel:
            grid[ys.index(float(r[ky])), xs.index(float(r[kx]))] = float(r[col])
        im = ax.pcolormesh(np.arange(len(xs) + 1), np.arange(len(ys) + 1), grid, shading="flat")
        ax.set_xticks(np.arange(len(xs)) + 0.5, [f"{v:g}" for v in xs], fontsize=7)
        ax.set_yticks(np.arange(len(ys)) + 0.5, [f"{v:g}" for v in ys], fontsize=7)
        ax.set_xlabel(kx)
        ax.set_ylabel(ky)
        ax.set_title(("std of " if campaign else "") + label, fontsize=9)
        fig.colorbar(im, ax=ax)
    fig.suptitle(title)
    fig.tight_layout()
    plot_common.save(fig, out, "sweep_heatmap", args.format)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
