"""Bad input raises ValueError with the CLI's one-line message (its stderr without the prefix)."""
import tomllib

import pytest

import sinsalign
from conftest import SEED, SEED_MC, cli_error, short_scenario, to_toml


def load(path):
    with open(path, "rb") as f:
        return tomllib.load(f)


def bad_scenarios():
    d = load(SEED)
    yield "latitude", {**d, "site": {**d["site"], "latitude_deg": 95.0}}
    yield "typo", {**d, "site": {"latitude_dg": 45.0, "azimuth_deg": 45.0}}
    yield "missing_table", {k: v for k, v in d.items() if k != "gyro"}
    yield "vector", {**d, "body": {"alpha0_arcmin": [1.0, 2.0]}}
    yield "nan", {**d, "accel": {**d["accel"], "quantum_mps": float("nan")}}
    yield "string", {**d, "accel": {**d["accel"], "quantum_mps": "1e-3"}}
    yield "bool", {**d, "accel": {**d["accel"], "quantum_mps": True}}
    yield "unknown_table", {**d, "sitee": {"x": 1}}
    yield "toplevel", {"name": "seed", **d}
    yield "t_multiple", {**d, "timing": {**d["timing"], "t_s": 0.0505}}


@pytest.mark.parametrize("name,d", list(bad_scenarios()), ids=[n for n, _ in bad_scenarios()])
def test_bad_scenario_path_and_dict(tmp_path, name, d):
    path = tmp_path / f"{name}.toml"
    path.write_text(to_toml(d) if "toplevel" not in name else
                    'name = "seed"\n' + to_toml({k: v for k, v in d.items() if k != "name"}))
    want = cli_error("align", path)
    with pytest.raises(ValueError) as e:
        sinsalign.align(str(path))
    assert str(e.value) == want
    # the dict is written as TOML in the same layout, so only the source name differs
    with pytest.raises(ValueError) as e:
        sinsalign.align(d)
    assert str(e.value) == want.replace(str(path), "<dict>")


def test_missing_file(tmp_path):
    path = tmp_path / "nope.toml"
    want = cli_error("align", path)
    with pytest.raises(ValueError) as e:
        sinsalign.align(str(path))
    assert str(e.value) == want
    for f in (sinsalign.simulate, sinsalign.compare):
        with pytest.raises(ValueError, match="nope.toml"):
            f(path)
    with pytest.raises(ValueError, match="nope.toml"):
        sinsalign.montecarlo(path, 2, 1)


@pytest.mark.parametrize("seed", [-1, 2**64])
def test_bad_seed(seed):
    want = cli_error("align", SEED, "--seed", seed)
    with pytest.raises(ValueError) as e:
        sinsalign.align(SEED, seed=seed)
    assert str(e.value) == want
    want = cli_error("montecarlo", SEED_MC, "--runs", 2, "--seed", seed)
    with pytest.raises(ValueError) as e:
        sinsalign.montecarlo(SEED_MC, 2, seed)
    assert str(e.value) == want


@pytest.mark.parametrize("run", [-2, 10000001])
def test_bad_run(run):
    want = cli_error("align", SEED, "--run", run)
    with pytest.raises(ValueError) as e:
        sinsalign.align(SEED, run=run)
    assert str(e.value) == want


@pytest.mark.parametrize("runs,threads", [(0, 1), (10000001, 1), (2, -1), (2, 1025)])
def test_bad_runs_threads(runs, threads):
    want = cli_error("montecarlo", SEED_MC, "--runs", runs, "--seed", 1, "--threads", threads)
    with pytest.raises(ValueError) as e:
        sinsalign.montecarlo(SEED_MC, runs, 1, threads=threads)
    assert str(e.value) == want


def test_bad_method_and_types(tmp_path):
    path, d = short_scenario(tmp_path)
    for call in (lambda: sinsalign.align(path, method="lueneberger"),
                 lambda: sinsalign.montecarlo(path, 2, 1, method="x"),
                 lambda: sinsalign.align_increments(path, [], [], [], method="x")):
        with pytest.raises(ValueError, match=r"unknown method .* \(known: luenberger"):
            call()
    with pytest.raises(TypeError):
        sinsalign.align(42)
    with pytest.raises(ValueError, match=r"^<dict>: site.latitude_deg = None: not a TOML value"):
        sinsalign.align({**d, "site": {**d["site"], "latitude_deg": None}})
    with pytest.raises(ValueError, match="keys must be strings"):
        sinsalign.align({**d, "site": {1: 2}})


def test_self_referential_and_deep_containers():
    """A dict that refers to itself, or nests far deeper than a scenario, is a ValueError that
    names the key, not a crash of the interpreter (issue 21)."""
    d = load(SEED)
    loop = []
    loop.append(loop)
    cyclic = {**d, "accel": {**d["accel"], "bias_mps2": loop}}
    with pytest.raises(ValueError, match=r"accel\.bias_mps2.*nested deeper than 8 levels"):
        sinsalign.align(cyclic)
    table = {}
    table["x"] = table
    with pytest.raises(ValueError, match=r"nested deeper than 8 levels"):
        sinsalign.align({**d, "site": {**d["site"], "t": table}})
    huge = {**d, "gyro": {**d["gyro"], "drift_degph": [0.1] * 2_000_000}}
    with pytest.raises(ValueError, match=r"larger than 1 MiB"):
        sinsalign.align(huge)
