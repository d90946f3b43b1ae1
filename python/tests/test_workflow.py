"""check(), sweep(), noise(), compare(runs=N) and frame() (issue 24): each the CLI command's
JSON as a dict, the same numbers; frame() the table of a result as a pandas DataFrame."""
import math

import numpy as np
import pytest

import sinsalign
from conftest import SEED, assert_same, cli_error, cli_json, run_cli, short_scenario


def test_check_is_the_cli_check(tmp_path):
    c = sinsalign.check(SEED)
    assert c["valid"] is True
    lines = run_cli("check", SEED).stdout.splitlines()
    assert lines[0] == f"{SEED}: valid ({c['summary']})"
    assert [line.strip() for line in lines[1:]] == c["set_up"]
    assert c["observer_time_line"] == {"filter_start_s": 2.0, "coarse_from_s": 2.0,
                                       "start_s": 60.0}
    # a short run: the observers' start follows the averaging start (docs/scenario.md)
    path, _ = short_scenario(tmp_path)
    assert sinsalign.check(path)["observer_time_line"]["start_s"] == pytest.approx(36.0)
    with pytest.raises(ValueError, match=r"missing table \[site\]"):
        sinsalign.check({"timing": {"t_s": -1.0}})


def test_sweep_is_the_cli_sweep(tmp_path):
    path, _ = short_scenario(tmp_path)
    sets = ["site.latitude_deg=40,50"]
    want = cli_json("sweep", path, "--set", sets[0], "--threads", 1, out=tmp_path / "s.json")
    got = sinsalign.sweep(path, sets, threads=2)
    assert_same(got, want, 0.0)
    f = sinsalign.frame(got)
    assert len(f) == 2 and "point" in f.columns
    assert f["filter_errors.alpha_y_arcmin"].iloc[1] == pytest.approx(
        want["points"][1]["filter_errors"]["alpha_y_arcmin"], abs=0)
    with pytest.raises(TypeError, match="expected a path"):
        sinsalign.sweep({"timing": {}}, sets)
    with pytest.raises(ValueError, match="at least one"):
        sinsalign.sweep(path, [])


def test_noise_is_the_cli_noise(tmp_path):
    path, _ = short_scenario(tmp_path, gyro__arw_deg_rth=0.01, gyro__disturbance_degph=[0, 0, 0],
                             accel__disturbance_mps2=[0, 0, 0])
    log = tmp_path / "raw.csv"
    run_cli("simulate", path, "--raw", log, "--raw-format", "increments", "--seed", 5)
    want = cli_json("noise", log, out=tmp_path / "n.json")
    got = sinsalign.noise(log)
    assert_same(got, want, 0.0)
    for a in got["gyro"]["arw_deg_rth"]:
        assert a == pytest.approx(0.01, rel=0.1)
    f = sinsalign.frame(got)
    assert list(f.columns) == ["gyro.tau_s", "gyro.adev.x", "gyro.adev.y", "gyro.adev.z",
                               "accel.tau_s", "accel.adev.x", "accel.adev.y", "accel.adev.z"]
    auto = sinsalign.noise(log, config=path, window="auto")
    assert auto["window"]["chosen"] == "auto"
    with pytest.raises(ValueError, match="--window auto needs --config FILE"):
        sinsalign.noise(log, window="auto")
    with pytest.raises(ValueError, match='window = sometimes: allowed: "auto"'):
        sinsalign.noise(log, window="sometimes")


def test_compare_runs_is_the_cli_compare_runs(tmp_path):
    path, _ = short_scenario(tmp_path, gyro__arw_deg_rth=0.003)
    want = cli_json("compare", path, "--runs", 4, "--seed", 2, "--threads", 1,
                    out=tmp_path / "c.json")
    got = sinsalign.compare(path, runs=4, seed=2, threads=2)
    assert_same(got, want, 0.0)
    f = sinsalign.frame(got)
    assert len(f) == len(got["points"])
    with pytest.raises(ValueError, match="must be a decimal integer in \\[2, 10000000\\]"):
        sinsalign.compare(path, runs=1)
    with pytest.raises(ValueError, match="set and zip apply to runs=N"):
        sinsalign.compare(path, set=["timing.duration_s=100"])


def test_frame_of_a_history():
    r = sinsalign.align(SEED, history=True)
    f = sinsalign.frame(r)
    assert len(f) == len(r["history"]["t_s"])
    assert np.array_equal(f["mean.alpha_y_rad"].to_numpy(), r["history"]["mean"][:, 1])
    assert math.isclose(f["t_s"].iloc[-1], 600.0)
    with pytest.raises(ValueError, match="no table in this result"):
        sinsalign.frame(sinsalign.align(SEED))
