"""montecarlo(): the summary of `sinsalign montecarlo --json`, every statistic."""
import pytest

import sinsalign
from conftest import SEED_MC, assert_same, cli_json, short_scenario


@pytest.fixture
def short_mc(tmp_path):
    return short_scenario(tmp_path, name="mc.toml", base=SEED_MC)


@pytest.mark.parametrize("threads", [1, 2])
def test_montecarlo_equals_cli(short_mc, tmp_path, threads):
    path, d = short_mc
    want = cli_json("montecarlo", path, "--runs", 6, "--seed", 42, "--threads", 2,
                    out=tmp_path / "mc.json")
    got = sinsalign.montecarlo(path, runs=6, seed=42, threads=threads)
    assert_same(got, want, 1e-12)
    from_dict = sinsalign.montecarlo(d, 6, 42, threads=threads)
    assert from_dict["scenario_file"] == "<dict>"
    from_dict["scenario_file"] = want["scenario_file"]
    assert_same(from_dict, want, 1e-12)


def test_montecarlo_method_equals_cli(short_mc, tmp_path):
    path, _ = short_mc
    want = cli_json("montecarlo", path, "--runs", 3, "--seed", 1, "--method", "kalman",
                    out=tmp_path / "mc.json")
    assert_same(sinsalign.montecarlo(path, 3, 1, method="kalman"), want, 1e-12)


def test_montecarlo_replay_is_align_run(short_mc):
    """Run k of campaign S is align(seed=S, run=k): the campaign's max |error| bounds it."""
    path, _ = short_mc
    mc = sinsalign.montecarlo(path, runs=2, seed=9)
    for k in range(2):
        a = sinsalign.align(path, seed=9, run=k)
        err = a["filter"]["minus_truth"]["alpha_arcmin"][2]
        assert abs(err) <= mc["errors"]["alpha_z_arcmin"]["max_abs"] * (1 + 1e-12)
