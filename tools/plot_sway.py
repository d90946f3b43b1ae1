#!/usr/bin/python3
"""The swaying launcher's signals and what the compensation does with them (docs/sway.md).

    /usr/bin/python3 tools/plot_sway.py SWAY_CSV OUT_FILE [--format png|pdf|svg] [--title NAME]

reads a CSV with the columns t_s, theta_{x,y,z}_arcsec (the sway θ), drate_{x,y,z}_degph and
dforce_{x,y,z}_mps2 (the gyro rate and specific force minus the static body's, per T1 tick), and
raw_mean_rate_err_degph, comp_mean_rate_err_degph, raw_mean_force_err_mps2,
comp_mean_force_err_mps2 (running means from 100 s minus the static body's, without and with the
compensator; empty before 100 s), and writes a four-panel figure (PNG at 300 dpi; --format
replaces OUT_FILE's extension). The first rows (t < 4 s) are plotted as time series, the rest as
the running means.
"""
import argparse
import csv
import math
import os
import sys

import plot_common

plot_common.setup()
import matplotlib.pyplot as plt  # noqa: E402

AXES = ("x", "y", "z")


def num(v):
    return float(v) if v not in ("", "nan", "-nan") else math.nan


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("out")
    plot_common.add_style_arguments(ap)
    args = ap.parse_args(argv[1:])
    with open(args.csv, newline="") as fh:
        rows = list(csv.DictReader(fh))
    early = [r for r in rows if float(r["t_s"]) <= 4.0]
    late = [r for r in rows if not math.isnan(num(r["raw_mean_rate_err_degph"]))]
    t_e = [float(r["t_s"]) for r in early]
    t_l = [float(r["t_s"]) for r in late]
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    for a in AXES:
        ax[0][0].plot(t_e, [num(r["theta_%s_arcsec" % a]) for r in early], label="about " + a)
        ax[0][1].plot(t_e, [num(r["drate_%s_degph" % a]) for r in early], label="axis " + a)
        ax[1][0].plot(t_e, [num(r["dforce_%s_mps2" % a]) for r in early], label="axis " + a)
    ax[0][0].set_ylabel("sway θ, ″")
    ax[0][1].set_ylabel("gyro rate − static, °/h")
    ax[1][0].set_ylabel("specific force − static, m/s²")
    for a in (ax[0][0], ax[0][1], ax[1][0]):
        a.set_xlabel("t, s")
        a.legend(loc="upper right", fontsize=8)
        a.grid(True, alpha=0.3)
    b = ax[1][1]
    b.semilogy(t_l, [num(r["raw_mean_rate_err_degph"]) for r in late], color="tab:red",
               label="rate, uncompensated (°/h)")
    b.semilogy(t_l, [num(r["comp_mean_rate_err_degph"]) for r in late], color="tab:red", ls="--",
               label="rate, compensated (°/h)")
    b.semilogy(t_l, [num(r["raw_mean_force_err_mps2"]) for r in late], color="tab:blue",
               label="force, uncompensated (m/s²)")
    b.semilogy(t_l, [num(r["comp_mean_force_err_mps2"]) for r in late], color="tab:blue", ls="--",
               label="force, compensated (m/s²)")
    b.axhline(0.002, color="tab:red", lw=0.8, ls=":")
    b.axhline(2e-5, color="tab:blue", lw=0.8, ls=":")
    b.set_xlabel("t, s (running mean from 100 s)")
    b.set_ylabel("|mean − static body|")
    b.legend(loc="lower left", fontsize=8)
    b.grid(True, which="both", alpha=0.3)
    fig.suptitle(plot_common.titled(args.title, "sway 60″ at 2 Hz, phases (0, 90°, 216°), lever arm "
                                    "3 m: signals and means (dotted: the 0.002 °/h and 2e-5 m/s² targets)"))
    fig.tight_layout()
    stem, _ = os.path.splitext(args.out)
    plot_common.save(fig, os.path.dirname(stem) or ".", os.path.basename(stem), args.format)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
