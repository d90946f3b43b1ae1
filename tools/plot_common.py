#!/usr/bin/python3
"""What the sinsalign plot tools share: the --format/--title arguments, the style, saving.

Every tools/plot_*.py takes its positional arguments first, then
    --format png|pdf|svg   (png at 300 dpi; default png)
    --title NAME           (the scenario's name, put in front of every title)
as `sinsalign ... --plot DIR --plot-format FMT` passes them.
"""
import argparse
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FORMATS = ("png", "pdf", "svg")
DPI = 300


def add_style_arguments(parser):
    parser.add_argument("--format", choices=FORMATS, default="png",
                        help="figure file format (png at 300 dpi, pdf, svg); default png")
    parser.add_argument("--title", default="", help="scenario name shown in every title")


def parse_arguments(doc, *positional, argv=None):
    """A tool's positional arguments (named), then --format and --title; sets the style up.
    `doc` is the tool's docstring: its first line describes the tool in --help."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    for name in positional:
        parser.add_argument(name)
    add_style_arguments(parser)
    args = parser.parse_args(argv)
    setup()
    return args


def load_json(path):
    """The JSON document a `sinsalign ... --plot` command wrote beside its CSV."""
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def setup():
    """A compact style that stays legible at report size."""
    plt.rcParams.update({
        "font.size": 8,
        "axes.titlesize": 8.5,
        "axes.labelsize": 8,
        "legend.fontsize": 7,
        "xtick.labelsize": 7,
        "ytick.labelsize": 7,
        "figure.titlesize": 10,
        "lines.linewidth": 1.0,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "savefig.bbox": "tight",
        "savefig.pad_inches": 0.05,
    })


def titled(name, text):
    """The scenario's name in front of a title."""
    return f"{name}: {text}" if name else text


def save(fig, outdir, stem, fmt):
    """Writes OUTDIR/STEM.FMT (300 dpi for png) and closes the figure; returns the path."""
    os.makedirs(outdir, exist_ok=True)
    path = os.path.join(outdir, f"{stem}.{fmt}")
    kwargs = {"dpi": DPI} if fmt == "png" else {}
    fig.savefig(path, format=fmt, **kwargs)
    plt.close(fig)
    if fmt == "png":
        shrink_png(path)
    return path


def shrink_png(path):
    """Re-encodes a PNG with an adaptive 256-colour palette (a third of the size for line plots),
    keeping its 300 dpi; left as it is when Pillow is missing."""
    try:
        from PIL import Image
    except ImportError:
        return
    with Image.open(path) as im:
        small = im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT
                                           if hasattr(Image, "Quantize") else 0)
        small.load()
    small.save(path, optimize=True, dpi=(DPI, DPI))
