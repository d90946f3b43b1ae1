"""align(), compare(), methods(): the numbers of `sinsalign align --json`, bit for bit."""
import tomllib

import numpy as np
import pytest

import sinsalign
from conftest import SEED, assert_same, cli_json, short_scenario


def test_module_basics():
    assert sinsalign.methods()[0] == "luenberger"
    assert set(sinsalign.methods()) >= {"luenberger", "kalman", "i0"}
    assert isinstance(sinsalign.__version__, str) and sinsalign.__version__.count(".") == 2
    assert "arcmin" in sinsalign.align.__doc__
    assert "ValueError" in sinsalign.align.__doc__


def test_align_path_equals_cli(tmp_path):
    want = cli_json("align", SEED, out=tmp_path / "a.json")
    got = sinsalign.align(str(SEED))
    assert_same(got, want, 1e-12)
    assert got["scenario_file"] == str(SEED)
    assert sinsalign.align(SEED)["filter"] == got["filter"]  # os.PathLike


def test_align_dict_equals_cli(tmp_path):
    want = cli_json("align", SEED, out=tmp_path / "a.json")
    with open(SEED, "rb") as f:
        d = tomllib.load(f)
    got = sinsalign.align(d)
    assert got["scenario_file"] == "<dict>"
    got["scenario_file"] = want["scenario_file"]
    assert_same(got, want, 1e-12)


@pytest.mark.parametrize("method", ["luenberger", "kalman", "i0"])
def test_align_methods_seed_run_equal_cli(tmp_path, method):
    path, _ = short_scenario(tmp_path, base=SEED)
    want = cli_json("align", path, "--method", method, "--seed", 7, "--run", 3,
                    out=tmp_path / "a.json")
    got = sinsalign.align(path, method=method, seed=7, run=3)
    assert_same(got, want, 1e-12)


def test_align_big_seed_equals_cli(tmp_path):
    path, _ = short_scenario(tmp_path)
    seed = 2**64 - 1
    want = cli_json("align", path, "--seed", seed, out=tmp_path / "a.json")
    assert_same(sinsalign.align(path, seed=seed), want, 1e-12)


def test_history_arrays(short):
    path, _ = short
    r = sinsalign.align(path, history=True)
    h = r.pop("history")
    n = len(h["t_s"])
    assert n == 120 * 20
    for k in ("chi", "chi_f", "mean", "rate"):
        assert h[k].shape == (n, 6) and h[k].dtype == np.float64
    np.testing.assert_allclose(h["t_s"][:3], [0.05, 0.10, 0.15])
    # the last running mean is the result (44): alpha in rad -> arcmin
    arcmin = 180 * 60 / np.pi
    np.testing.assert_allclose(h["mean"][-1, :3] * arcmin, r["filter"]["alpha_arcmin"],
                               rtol=0, atol=1e-9)
    assert r == sinsalign.align(path)  # the history never changes the numbers


def test_compare_equals_align(short):
    path, _ = short
    c = sinsalign.compare(path, seed=5)
    assert list(c) == sinsalign.methods()
    for m, got in c.items():
        assert got == sinsalign.align(path, method=m, seed=5), m
    ch = sinsalign.compare(path, seed=5, history=True)
    for m in c:
        h = ch[m].pop("history")
        assert set(h) == {"t_s", "chi", "chi_f", "mean", "rate"}
        assert h["chi"].shape == (len(h["t_s"]), 6)
        assert ch[m] == c[m]
