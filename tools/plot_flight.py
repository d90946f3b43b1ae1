#!/usr/bin/python3
"""Error growth over a flight with the alignment's result (docs/navigation.md).

    /usr/bin/python3 tools/plot_flight.py FLIGHT_CSV [FLIGHT_JSON] OUTDIR [--format png|pdf|svg] [--title NAME]

reads the history written by `sinsalign fly --csv` (columns t_s, truth_v*, truth_p*, then
{ideal,aligned,predicted}_{dv,dp,psi}{x,y,z}) and the JSON of `sinsalign fly --json`, and writes
OUTDIR/flight_velocity_error.FMT (aligned navigator minus truth against the prediction of the
error budget, per axis of frame i), OUTDIR/flight_position_error.FMT (the same for the position)
and OUTDIR/flight_ideal_error.FMT (the integrator's own error with error-free increments, on a
logarithmic scale). The JSON is optional: without it the titles carry no numbers. PNG at 300 dpi.
"""
import argparse
import csv
import json
import math
import sys

import plot_common

AXES = ("x", "y", "z")
COLORS = ("tab:blue", "tab:orange", "tab:green")


def read_history(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise SystemExit(f"{path}: no rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def read_json(path):
    try:
        with open(path) as fh:
            return json.load(fh).get("flight", {})
    except (OSError, ValueError) as e:
        print(f"plot_flight: {path}: {e}; titles without numbers", file=sys.stderr)
        return {}


def vector_norm(cols, stem, unit):
    keys = [f"{stem}{a}_{unit}" for a in AXES]
    return [math.sqrt(sum(cols[k][i] ** 2 for k in keys)) for i in range(len(cols["t_s"]))]


def plot_aligned(plt, cols, flight, what, unit, label, name):
    t = cols["t_s"]
    fig, (ax, res) = plt.subplots(2, 1, figsize=(6.5, 5.4), sharex=True,
                                  gridspec_kw={"height_ratios": [2.2, 1.0]})
    unit_text = unit.replace("mps", "m/s")
    for a, c in zip(AXES, COLORS):
        aligned = cols[f"aligned_d{what}{a}_{unit}"]
        predicted = cols[f"predicted_d{what}{a}_{unit}"]
        ax.plot(t, aligned, color=c, lw=1.6, label=f"navigator with the alignment's result, axis {a}_i")
        ax.plot(t, predicted, color="k", lw=0.8, ls="--",
                label="prediction of the error budget" if a == "x" else None)
        res.plot(t, [u - v for u, v in zip(aligned, predicted)], color=c, lw=0.9, label=f"axis {a}_i")
    ax.set_ylabel(f"{label} error (navigator − truth), {unit_text}")
    title = f"{label} error of the flight with the alignment's result"
    aligned = flight.get("aligned", {})
    phi = aligned.get("attitude_error_arcmin")
    if phi:
        title += "\ninitial attitude error (true − estimate) = (" + ", ".join(f"{v:.2f}" for v in phi) + ")′"
    ax.set_title(plot_common.titled(name, title))
    ax.legend(loc="best")
    res.set_ylabel(f"navigator − prediction, {unit_text}")
    res.set_xlabel("time since the end of the alignment, s (axes of the launch frame at that time)")
    res.legend(loc="best", ncol=3)
    fig.tight_layout()
    return fig


def plot_ideal(plt, cols, name):
    t = cols["t_s"]
    dv = vector_norm(cols, "ideal_dv", "mps")
    dp = vector_norm(cols, "ideal_dp", "m")
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    floor = 1e-16
    ax.semilogy(t, [max(v, floor) for v in dv], label="velocity error magnitude, m/s")
    ax.semilogy(t, [max(v, floor) for v in dp], label="position error magnitude, m")
    ax.set_xlabel("time since the end of the alignment, s")
    ax.set_ylabel("error of the integration alone (m/s, m)")
    ax.set_title(plot_common.titled(name, "error-free increments and exact start: the strapdown "
                                    "integration's own error"))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="+", metavar="FLIGHT_CSV [FLIGHT_JSON] OUTDIR")
    plot_common.add_style_arguments(ap)
    args = ap.parse_args(argv)
    if len(args.paths) not in (2, 3):
        ap.error("expected FLIGHT_CSV [FLIGHT_JSON] OUTDIR")
    plot_common.setup()
    import matplotlib.pyplot as plt

    cols = read_history(args.paths[0])
    flight = read_json(args.paths[1]) if len(args.paths) == 3 else {}
    out = args.paths[-1]
    plot_common.save(plot_aligned(plt, cols, flight, "v", "mps", "velocity", args.title), out,
                     "flight_velocity_error", args.format)
    plot_common.save(plot_aligned(plt, cols, flight, "p", "m", "position", args.title), out,
                     "flight_position_error", args.format)
    plot_common.save(plot_ideal(plt, cols, args.title), out, "flight_ideal_error", args.format)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
