#!/usr/bin/python3
"""The Allan deviation of a static record and its fitted noise terms (sinsalign noise --plot DIR).

usage: plot_noise.py ALLAN.csv NOISE.json OUTDIR [--format png|pdf|svg] [--title NAME]
Writes OUTDIR/allan.FMT: two log-log panels (gyros in deg/h, accelerometers in m/s^2), each
axis's overlapping Allan deviation with its fitted model (solid) and the model's terms as
straight lines of their slopes (dashed: -1 angle/velocity noise, -1/2 white rate noise ARW/VRW,
+1/2 rate random walk; the Gauss-Markov bump dotted) and the fitted range shaded; the fitted
values with their sigma in the legend (docs/noise.md). PNG at 300 dpi.
"""
import numpy as np

import plot_common

AXES = ("x", "y", "z")
COLOURS = ("tab:blue", "tab:orange", "tab:green")


def gm_avar(t, tc):
    x = t / tc
    return np.where(x < 1e-3, (2 / 3) * x - 0.5 * x ** 2,
                    (2 * x - 3 + 4 * np.exp(-x) - np.exp(-2 * x)) / np.maximum(x, 1e-300) ** 2)


def terms(triad, i, gyro, t):
    """The fitted terms' Allan deviations in the panel's unit (deg/h or m/s^2) at T = t."""
    out = []
    if triad["model"][i] is None:
        return out
    # to the panel's unit: N (deg/rh -> deg/h/rs: x 60), K (deg/h/rh -> deg/h/rs: / 60)
    white = (triad["arw_deg_rth" if gyro else "vrw_mps_rth"][i] or 0) * (60 if gyro else 1 / 60)
    # Q in arcsec or m/s: sqrt(3) Q / T is in arcsec/s = deg/h, or m/s^2
    q_unit = triad["quantization_arcsec" if gyro else "quantization_mps"][i]
    walk = triad["rate_random_walk_degph_rth" if gyro else "acceleration_random_walk_mps2_rth"][i]
    sigma = triad["bias_instability_degph" if gyro else "bias_instability_mps2"][i]
    tc = triad["bias_correlation_s"][i]
    if q_unit:
        out.append((np.sqrt(3) * q_unit / t, "--", "Q, angle noise (−1)" if gyro else "Q, velocity noise (−1)"))
    if white:
        out.append((white / np.sqrt(t), "-.", "N, ARW (−½)" if gyro else "N, VRW (−½)"))
    if walk:
        out.append(((walk / 60) * np.sqrt(t / 3), (0, (1, 1)), "K, rate random walk (+½)" if gyro else "K, acceleration random walk (+½)"))
    if sigma and tc:
        out.append((sigma * np.sqrt(gm_avar(t, tc)), ":", f"GM σ, τc {tc:.3g} s"))
    return out


def label_of(triad, i, gyro):
    if triad["model"][i] is None:
        return f"{AXES[i]}: not fitted"
    w = triad["arw_deg_rth" if gyro else "vrw_mps_rth"][i]
    ws = triad["arw_sigma_deg_rth" if gyro else "vrw_sigma_mps_rth"][i]
    name = "ARW" if gyro else "VRW"
    if w is None:
        text = f"{AXES[i]}: {name} not seen"
    else:
        text = f"{AXES[i]}: {name} {w:.3g} ± {ws:.2g} {'°/√h' if gyro else 'm/s/√h'}"
    s = triad["bias_instability_degph" if gyro else "bias_instability_mps2"][i]
    if s:
        ss = triad["bias_instability_sigma_degph" if gyro else "bias_instability_sigma_mps2"][i]
        text += f", GM {s:.3g} ± {ss:.2g} {'°/h' if gyro else 'm/s²'}"
    return text


def panel(ax, triad, gyro, fmt_title):
    t = np.array(triad["curves"]["tau_s"])
    for i, axis in enumerate(AXES):
        adev = np.array(triad["curves"]["adev"][axis])
        ax.loglog(t, adev, ".", ms=2.5, color=COLOURS[i], label=label_of(triad, i, gyro))
        model = np.array(triad["curves"]["model_adev"][axis])
        if model.any():
            ax.loglog(t, model, "-", color=COLOURS[i], lw=0.9)
            for y, style, name in terms(triad, i, gyro, t):
                ax.loglog(t, y, linestyle=style, color=COLOURS[i], lw=0.6, alpha=0.7,
                          label=name if i == 0 else None)
            lo, hi = triad["fit_from_s"][i], triad["fit_to_s"][i]
            if i == 0:
                ax.axvspan(lo, hi, color="0.9", zorder=0, label="fitted range (x)")
    ax.set_xlabel("cluster time T, s")
    ax.set_ylabel("Allan deviation, °/h" if gyro else "Allan deviation, m/s²")
    ax.set_title(fmt_title)
    ymin = min(np.min(np.array(triad["curves"]["adev"][a])) for a in AXES)
    ymax = max(np.max(np.array(triad["curves"]["adev"][a])) for a in AXES)
    ax.set_ylim(ymin / 3, ymax * 3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=6, frameon=False)


def main():
    a = plot_common.parse_arguments(__doc__, "csv", "json", "outdir")
    doc = plot_common.load_json(a.json)
    import matplotlib.pyplot as plt
    fig, axs = plt.subplots(1, 2, figsize=(7.2, 4.6))
    where = f"{doc['window']['from_s']:.6g}–{doc['window']['to_s']:.6g} s of {doc['log_file']}"
    panel(axs[0], doc["gyro"], True, "gyros")
    panel(axs[1], doc["accel"], False, "accelerometers")
    fig.suptitle(plot_common.titled(
        a.title, f"overlapping Allan deviation and the fitted noise terms\n{where}"))
    plot_common.save(fig, a.outdir, "allan", a.format)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
