#!/usr/bin/python3
"""Accuracy of every method over paired Monte Carlo runs (sinsalign compare FILE --runs N --plot DIR).

usage: plot_compare_runs.py RUNS.csv RUNS.json OUTDIR [--format png|pdf|svg] [--title NAME]
Writes OUTDIR/accuracy.FMT: each method's heading, pitch and roll spread (1 sigma, arcmin) with
its 95 % interval as error bars and its own prediction (open marker) where it has one, against
the record's length (or the points' order when the record does not change). PNG at 300 dpi.
"""

import plot_common

MARKERS = ("o", "s", "^", "D", "v", "P")


def main():
    a = plot_common.parse_arguments(__doc__, "csv", "json", "outdir")
    import matplotlib.pyplot as plt
    doc = plot_common.load_json(a.json)
    points = doc["points"]
    durations = [pt["duration_s"] for pt in points]
    by_time = len(set(durations)) == len(durations) and len(points) > 1
    x = durations if by_time else list(range(len(points)))
    methods = list(points[0]["methods"].keys())
    from matplotlib.ticker import NullFormatter
    fig, axs = plt.subplots(1, 3, figsize=(7.2, 3.2), constrained_layout=True)
    for k, (angle, label) in enumerate((("heading", "heading"), ("pitch", "pitch"),
                                        ("roll", "roll"))):
        ax = axs[k]
        for i, m in enumerate(methods):
            s = [pt["methods"][m][angle + "_arcmin"] for pt in points]
            y = [v["std"] for v in s]
            lo = [v["std"] - v["std_ci95"][0] for v in s]
            hi = [v["std_ci95"][1] - v["std"] for v in s]
            dx = [xx * (1 + 0.01 * (i - 1)) if by_time else xx + 0.08 * (i - 1) for xx in x]
            ax.errorbar(dx, y, yerr=[lo, hi], marker=MARKERS[i % len(MARKERS)], ms=3.5,
                        capsize=2, lw=0.9, label=f"{m} (95 % CI)")
            pred = [v["predicted_std"] for v in s]
            if any(v is not None for v in pred):
                ax.plot(dx, [v if v is not None else float("nan") for v in pred],
                        marker=MARKERS[i % len(MARKERS)], mfc="none", ls=":", lw=0.8,
                        color=ax.lines[-1].get_color(), label=f"{m}: its prediction")
        ax.set_xlabel("alignment time, s" if by_time else "point")
        ax.set_ylabel(f"{label} error, 1σ, arcmin")
        ax.set_title(f"{label} (estimate − truth)")
        if by_time:
            ax.set_xscale("log")
            ax.set_xticks(x)
            ax.set_xticklabels([f"{v:g}" for v in x])
            ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylim(bottom=0)
        if k == 0:
            ax.legend(fontsize=6)
    fig.suptitle(plot_common.titled(
        a.title, f"accuracy of every method over {doc['runs']} paired Monte Carlo runs "
                 f"(seed {doc['seed']})"))
    plot_common.save(fig, a.outdir, "accuracy", a.format)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
