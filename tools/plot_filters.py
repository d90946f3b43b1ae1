#!/usr/bin/python3
"""Frequency-response plots of the alignment's filters, like the seed's figures 2-5.

    /usr/bin/python3 tools/plot_filters.py DIR [--out OUTDIR] [--edge NAME=HZ ...]
                                           [--format png|pdf|svg] [--title NAME]

reads DIR/filter_t1.csv, DIR/filter_t.csv, DIR/filter_chi.csv and DIR/running_mean.csv
(columns f_hz,gain,gain_db,phase_deg, as written by sinsalign::response_csv) and writes
OUTDIR/filter_t1.FMT, filter_t.FMT, filter_chi.FMT and running_mean.FMT (OUTDIR defaults to
DIR; PNG at 300 dpi): gain in dB against a logarithmic frequency axis, the pass-band edge as a dashed line and
the stop-band points of docs/filters.md labelled with their attenuation. A missing CSV is
skipped with a note; the exit status is 1 if none was found.
"""
import argparse
import csv
import math
import os
import sys

import plot_common

plot_common.setup()
import matplotlib.pyplot as plt  # noqa: E402

# name -> (title, default edge in Hz, stop-band points in Hz, lowest dB shown, edge label)
FIGURES = {
    "filter_t1": ("prefilter of the increments at the sensor period T1", 1.0,
                  [3.7, 10.0, 20.0, 40.0, 480.0], -320.0, "pass-band edge"),
    "filter_t": ("filter of the rates and accelerations at the alignment step T", 0.02,
                 [0.25, 1.0, 5.0], -320.0, "pass-band edge"),
    "filter_chi": ("smoothing filter of the estimates at the alignment step T", 0.05,
                   [0.25, 1.0, 5.0], -320.0, "pass-band edge"),
    # the running mean's first zero 1/(nT) = 1/150 s plays the edge
    "running_mean": ("running mean over the averaging window", 1.0 / 150.0,
                     [0.01, 0.25, 1.0], -120.0, "first zero"),
}


def read_csv(path):
    f_hz, gain_db = [], []
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            f_hz.append(float(row["f_hz"]))
            gain_db.append(float(row["gain_db"]))
    if len(f_hz) < 2:
        raise ValueError(f"{path}: fewer than two rows")
    return f_hz, gain_db


def interp_log(f_hz, gain_db, f):
    """gain_db at f, linear in log f between the tabulated points (None outside the table)."""
    if f < f_hz[0] or f > f_hz[-1]:
        return None
    for i in range(1, len(f_hz)):
        if f <= f_hz[i]:
            l0, l1 = math.log10(f_hz[i - 1]), math.log10(f_hz[i])
            w = 0.0 if l1 == l0 else (math.log10(f) - l0) / (l1 - l0)
            return gain_db[i - 1] + w * (gain_db[i] - gain_db[i - 1])
    return gain_db[-1]


def plot(f_hz, gain_db, title, edge_hz, points, lowest_db, edge_label, out_dir, stem, style):
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    ax.semilogx(f_hz, gain_db, color="tab:blue", linewidth=1.3, label="gain of the filter")
    floor = max(min(gain_db), lowest_db)
    ax.set_ylim(floor - 10.0, max(10.0, max(gain_db) + 5.0))
    ax.set_xlim(f_hz[0], f_hz[-1])
    if f_hz[0] <= edge_hz <= f_hz[-1]:
        ax.axvline(edge_hz, color="tab:green", linestyle="--", linewidth=1.0,
                   label=f"{edge_label}: {edge_hz:.4g} Hz")
    for f in points:
        g = interp_log(f_hz, gain_db, f)
        if g is None:
            continue
        ax.plot([f], [g], "o", color="tab:red", markersize=3.5,
                label="attenuation at a disturbance frequency" if f == points[0] else None)
        ax.annotate(f"{f:g} Hz\n{g:.1f} dB", (f, g), textcoords="offset points", xytext=(6, 6),
                    fontsize=8, color="tab:red")
    ax.set_xlabel("frequency, Hz")
    ax.set_ylabel("gain, dB")
    ax.set_title(plot_common.titled(style.title, title))
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(loc="lower left")
    fig.tight_layout()
    return plot_common.save(fig, out_dir, stem, style.format)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", help="directory holding the CSV files")
    ap.add_argument("--out", help="directory for the PNG files (default: DIR)")
    ap.add_argument("--edge", action="append", default=[], metavar="NAME=HZ",
                    help="override the marked edge, e.g. filter_t1=0.8 (repeatable)")
    plot_common.add_style_arguments(ap)
    args = ap.parse_args(argv)
    out_dir = args.out or args.dir
    os.makedirs(out_dir, exist_ok=True)
    edges = {name: spec[1] for name, spec in FIGURES.items()}
    for item in args.edge:
        name, _, value = item.partition("=")
        if name not in FIGURES or not value:
            ap.error(f"--edge {item}: expected NAME=HZ with NAME in {', '.join(FIGURES)}")
        edges[name] = float(value)
    found = 0
    for name, (title, _, points, lowest_db, edge_label) in FIGURES.items():
        path = os.path.join(args.dir, name + ".csv")
        if not os.path.exists(path):
            print(f"plot_filters: {path} not found, skipped", file=sys.stderr)
            continue
        f_hz, gain_db = read_csv(path)
        plot(f_hz, gain_db, title, edges[name], points, lowest_db, edge_label, out_dir, name, args)
        found += 1
    return 0 if found else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
