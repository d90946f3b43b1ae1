#!/usr/bin/python3
"""Sweeps the launch azimuth (site.azimuth_deg) of a scenario over 0..330 deg in steps of 30 and
plots the time-domain azimuth error (filter minus truth, alpha_y in arcmin) of every method.

    /usr/bin/python3 examples/sweep_azimuth.py OUT.png [SCENARIO.toml] [--seed S]

SCENARIO defaults to scenarios/seed.toml. Prints one row per azimuth; writes the figure to OUT.png.
"""
import argparse
import pathlib
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import sinsalign  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="the figure (PNG)")
    ap.add_argument("scenario", nargs="?", default=str(ROOT / "scenarios" / "seed.toml"))
    ap.add_argument("--seed", type=int, default=0, help="seed of the random sensor errors")
    a = ap.parse_args()

    with open(a.scenario, "rb") as f:
        scenario = tomllib.load(f)
    azimuths = list(range(0, 360, 30))
    errors = {m: [] for m in sinsalign.methods()}
    print("azimuth_deg " + " ".join(f"{m:>12}" for m in errors) + "   (alpha_y error, arcmin)")
    for az in azimuths:
        scenario["site"]["azimuth_deg"] = float(az)
        results = sinsalign.compare(scenario, seed=a.seed)  # every method on the same pulses
        for m, r in results.items():
            errors[m].append(r["filter"]["minus_truth"]["alpha_arcmin"][1])
        print(f"{az:11d} " + " ".join(f"{errors[m][-1]:12.4f}" for m in errors))

    fig, ax = plt.subplots(figsize=(7, 4))
    for m, e in errors.items():
        ax.plot(azimuths, e, marker="o", label=m)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("launch azimuth N (deg)")
    ax.set_ylabel("azimuth error α̂_y − α_y (arcmin)")
    ax.set_xticks(azimuths)
    ax.set_title(f"{pathlib.Path(a.scenario).name}: azimuth error vs launch azimuth")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
