#!/usr/bin/python3
"""Every method's error against time on a log scale, with the analytic limit and the information
bound: `sinsalign compare FILE --plot DIR` runs it as plot_compare.py CSV JSON DIR."""
import csv
import json
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    csv_path, json_path, out_dir = sys.argv[1:4]
    fmt = "png"
    if "--format" in sys.argv:
        fmt = sys.argv[sys.argv.index("--format") + 1]
    summary = json.load(open(json_path))
    rows = list(csv.DictReader(open(csv_path)))
    methods = list(summary["methods"].keys())
    t = [float(r["t_s"]) for r in rows]
    name = os.path.basename(summary.get("scenario_file", "scenario"))
    panels = [
        ("level (worst of the two tilts)", "arcmin",
         lambda r, m: max(abs(float(r[m + "_alpha_x_arcmin"])), abs(float(r[m + "_alpha_z_arcmin"]))),
         lambda e: max(abs(e["alpha_arcmin"][0]), abs(e["alpha_arcmin"][2])),
         lambda b: max(b["sigma_alpha_arcmin"][0], b["sigma_alpha_arcmin"][2])),
        ("azimuth", "arcmin",
         lambda r, m: abs(float(r[m + "_alpha_y_arcmin"])),
         lambda e: abs(e["alpha_arcmin"][1]),
         lambda b: b["sigma_alpha_arcmin"][1]),
        ("drift projections (worst of north and up)", "deg/h",
         lambda r, m: max(abs(float(r[m + "_eps_x3_degph"])), abs(float(r[m + "_eps_y3_degph"]))),
         lambda e: max(abs(e["eps3_degph"][0]), abs(e["eps3_degph"][1])),
         lambda b: max(b["sigma_eps3_degph"])),
    ]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 9), sharex=True)
    limit = summary["analytic_limit"]["minus_truth"]
    bound = summary["information_bound"]
    for ax, (title, unit, value, limit_of, bound_of) in zip(axes, panels):
        for m in methods:
            pts = [(ti, value(r, m)) for ti, r in zip(t, rows) if r[m + "_alpha_x_arcmin"] != ""]
            if pts:
                ax.plot([p[0] for p in pts], [max(p[1], 1e-12) for p in pts], label=m, lw=1.2)
        ax.axhline(max(limit_of(limit), 1e-12), color="k", ls="--", lw=1.0,
                   label="analytic limit (static errors)")
        if bound_of(bound) > 0:
            ax.axhline(bound_of(bound), color="gray", ls=":", lw=1.2,
                       label="information bound (1 sigma, white noise)")
        ax.set_yscale("log")
        ax.set_ylabel(f"|estimate - truth| [{unit}]")
        ax.set_title(f"{name}: {title}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    out = os.path.join(out_dir, f"compare.{fmt}")
    fig.savefig(out, dpi=300 if fmt == "png" else None)
    print(out)


if __name__ == "__main__":
    main()
