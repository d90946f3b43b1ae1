"""Shared fixtures of the Python tests: the CLI binary, the source tree, short scenarios."""
import json
import os
import pathlib
import subprocess
import tomllib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("SINSALIGN_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("SINSALIGN_CLI", str(SOURCE_DIR / "build" / "sinsalign"))
SEED = SOURCE_DIR / "scenarios" / "seed.toml"
SEED_MC = SOURCE_DIR / "scenarios" / "seed_montecarlo.toml"


def run_cli(*args, check=True):
    """Runs the CLI; returns the CompletedProcess (text)."""
    p = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"sinsalign {' '.join(map(str, args))}: {p.returncode}\n{p.stderr}")
    return p


def cli_json(*args, out):
    run_cli(*args, "--json", out, "-q")
    with open(out) as f:
        return json.load(f)


def cli_error(*args):
    """The CLI's one-line message for bad input, without the 'sinsalign: error: ' prefix."""
    p = run_cli(*args, check=False)
    assert p.returncode == 2, p
    line = p.stderr.strip()
    prefix = "sinsalign: error: "
    assert line.startswith(prefix), line
    return line[len(prefix):]


def short_scenario(tmp_path, name="short.toml", base=SEED, **edits):
    """A copy of a scenario with [timing] shortened to 120 s (and any table.key edits), as a
    TOML file; returns (path, dict)."""
    with open(base, "rb") as f:
        d = tomllib.load(f)
    d["timing"]["duration_s"] = 120.0
    d["timing"]["average_from_s"] = 90.0
    for key, value in edits.items():
        table, k = key.split("__")
        d[table][k] = value
    path = tmp_path / name
    path.write_text(to_toml(d))
    return path, d


def to_toml(d):
    lines = []
    for table, keys in d.items():
        lines.append(f"[{table}]")
        for k, v in keys.items():
            lines.append(f"{k} = {toml_value(v)}")
    return "\n".join(lines) + "\n"


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, str):
        return json.dumps(v)
    return repr(v)


def assert_same(a, b, tol, path="$"):
    """Every number of a equals b's within tol (relative to max(1, |b|)); same keys and strings."""
    if isinstance(b, dict):
        assert isinstance(a, dict), path
        assert list(a.keys()) == list(b.keys()), f"{path}: {list(a)} != {list(b)}"
        for k in b:
            assert_same(a[k], b[k], tol, f"{path}.{k}")
    elif isinstance(b, list):
        assert isinstance(a, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, tol, f"{path}[{i}]")
    elif isinstance(b, bool) or b is None or isinstance(b, str):
        assert a == b, f"{path}: {a!r} != {b!r}"
    else:
        assert abs(a - b) <= tol * max(1.0, abs(b)), f"{path}: {a!r} != {b!r}"


@pytest.fixture
def short(tmp_path):
    return short_scenario(tmp_path)
