#!/usr/bin/python3
"""Error growth over a flight with the alignment's result (issue 5, docs/navigation.md).

    /usr/bin/python3 tools/plot_flight.py FLIGHT_CSV [FLIGHT_JSON] OUTDIR

reads the history written by `sinsalign fly --csv` (columns t_s, truth_v*, truth_p*, then
{ideal,aligned,predicted}_{dv,dp,psi}{x,y,z}) and the JSON of `sinsalign fly --json`, and writes
OUTDIR/flight_velocity_error.png (aligned navigator minus truth against the prediction of the
error budget, per axis of frame i), OUTDIR/flight_position_error.png (the same for the position)
and OUTDIR/flight_ideal_error.png (the integrator's own error with error-free increments, on a
logarithmic scale). The JSON is optional: without it the titles carry no numbers.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

AXES = ("x", "y", "z")
COLORS = ("tab:blue", "tab:orange", "tab:green")


def read_history(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise SystemExit(f"{path}: no rows")
    cols = {k: [float(r[k]) for r in rows] for k in rows[0]}
    return cols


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


def plot_aligned(cols, flight, what, unit, label, outpath):
    t = cols["t_s"]
    fig, (ax, res) = plt.subplots(2, 1, figsize=(8.5, 7.0), sharex=True,
                                  gridspec_kw={"height_ratios": [2.2, 1.0]})
    unit_text = unit.replace("mps", "m/s")
    for a, c in zip(AXES, COLORS):
        aligned = cols[f"aligned_d{what}{a}_{unit}"]
        predicted = cols[f"predicted_d{what}{a}_{unit}"]
        ax.plot(t, aligned, color=c, lw=1.8, label=f"aligned, {a}_i")
        ax.plot(t, predicted, color="k", lw=0.9, ls="--", label="error budget" if a == "x" else None)
        res.plot(t, [u - v for u, v in zip(aligned, predicted)], color=c, lw=1.0, label=f"{a}_i")
    ax.set_ylabel(f"{label}: navigator minus truth, {unit_text}")
    title = f"{label.capitalize()} error of the flight with the alignment's result"
    aligned = flight.get("aligned", {})
    phi = aligned.get("attitude_error_arcmin")
    if phi:
        title += "\ninitial attitude error φ = (" + ", ".join(f"{v:.2f}" for v in phi) + ")′"
    ax.set_title(title, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    res.set_ylabel(f"aligned minus budget, {unit_text}")
    res.set_xlabel("time since the end of the alignment, s")
    res.grid(True, alpha=0.3)
    res.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(outpath, dpi=130)
    plt.close(fig)


def plot_ideal(cols, outpath):
    t = cols["t_s"]
    dv = vector_norm(cols, "ideal_dv", "mps")
    dp = vector_norm(cols, "ideal_dp", "m")
    fig, ax = plt.subplots(figsize=(8.5, 5.0))
    floor = 1e-16
    ax.semilogy(t, [max(v, floor) for v in dv], label="|δV|, m/s")
    ax.semilogy(t, [max(v, floor) for v in dp], label="|δp|, m")
    ax.set_xlabel("time since the end of the alignment, s")
    ax.set_ylabel("integrator's own error")
    ax.set_title("Error-free increments and exact start: the strapdown integration's error", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(outpath, dpi=130)
    plt.close(fig)


def main(argv):
    if len(argv) not in (3, 4):
        print(__doc__, file=sys.stderr)
        return 2
    cols = read_history(argv[1])
    flight = read_json(argv[2]) if len(argv) == 4 else {}
    out = argv[-1]
    os.makedirs(out, exist_ok=True)
    plot_aligned(cols, flight, "v", "mps", "velocity", os.path.join(out, "flight_velocity_error.png"))
    plot_aligned(cols, flight, "p", "m", "position", os.path.join(out, "flight_position_error.png"))
    plot_ideal(cols, os.path.join(out, "flight_ideal_error.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
