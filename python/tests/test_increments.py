"""simulate() and align_increments(): the raw log of `simulate --raw-format increments` and
`align --data` on it."""
import numpy as np
import pytest

import sinsalign
from conftest import assert_same, cli_json, run_cli


def read_log(path):
    """The rows of a raw log of the increments format: t_s, dtheta (N, 3), dv (N, 3)."""
    with open(path) as f:
        skip = sum(1 for line in f if line.startswith("#")) + 1  # comments, then the header
    data = np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2)
    return data[:, 0], data[:, 1:4], data[:, 4:7]


@pytest.fixture
def logged(short, tmp_path):
    path, d = short
    log = tmp_path / "raw.csv"
    run_cli("simulate", path, "--raw", log, "--raw-format", "increments", "--seed", 11)
    return path, d, log


def test_simulate_equals_raw_log(logged):
    path, _, log = logged
    s = sinsalign.simulate(path, seed=11)
    t, dth, dv = read_log(log)
    assert s["t_s"].shape == (120000,) and s["dtheta_rad"].shape == (120000, 3)
    assert np.array_equal(s["t_s"], t)
    assert np.array_equal(s["dtheta_rad"], dth)
    assert np.array_equal(s["dv_mps"], dv)


def test_align_increments_equals_align_data(logged, tmp_path):
    path, d, log = logged
    want = cli_json("align", path, "--data", log, out=tmp_path / "a.json")
    s = sinsalign.simulate(d, seed=11)
    got = sinsalign.align_increments(path, s["t_s"], s["dtheta_rad"], s["dv_mps"])
    del want["data_file"]
    # arrays carry no comment lines: the log's metadata is the one thing --data has beyond them
    assert not got["log_checks"]["metadata"]
    got["log_checks"]["metadata"] = want["log_checks"]["metadata"]
    assert_same(got, want, 1e-9)
    # and with the simulation itself: the same readings, so the same numbers
    assert_same(got["filter"], sinsalign.align(path, seed=11)["filter"], 1e-9)


def test_align_increments_checks_the_scenarios_means(short):
    """Issue 21: align --data refuses a log that is not of the scenario's sensors (its means);
    align_increments ran the same checks without those means, so gyro x and y swapped aligned
    with a scenario's truth and exit-free. Now it is refused the same way."""
    path, _ = short
    s = sinsalign.simulate(path)
    swapped = s["dtheta_rad"][:, [1, 0, 2]].copy()
    with pytest.raises(ValueError, match=r"the scenario's sensors give Omega_1\^c"):
        sinsalign.align_increments(path, s["t_s"], swapped, s["dv_mps"])


def test_align_increments_kalman_and_lists(logged, tmp_path):
    path, d, log = logged
    want = cli_json("align", path, "--data", log, "--method", "kalman", out=tmp_path / "a.json")
    t, dth, dv = read_log(log)
    # lists, and a Fortran-ordered array: converted, the same numbers
    got = sinsalign.align_increments(d, list(t), dth.tolist(), np.asfortranarray(dv),
                                     method="kalman")
    assert_same(got["filter"], want["filter"], 1e-9)


def test_align_increments_bad_arrays(short):
    path, _ = short
    s = sinsalign.simulate(path)
    t, a, v = s["t_s"], s["dtheta_rad"], s["dv_mps"]
    with pytest.raises(ValueError, match=r"the arrays hold 119999 rows: expected 120000 rows"):
        sinsalign.align_increments(path, t[:-1], a[:-1], v[:-1])
    with pytest.raises(ValueError, match=r"dv_mps has shape \(120000, 2\): expected \(N, 3\)"):
        sinsalign.align_increments(path, t, a, v[:, :2])
    with pytest.raises(ValueError, match=r"t_s has shape \(120000, 1\): expected \(N,\)"):
        sinsalign.align_increments(path, t[:, None], a, v)
    t2 = t.copy()
    t2[500] += 1e-3
    with pytest.raises(ValueError, match=r"^t_s\[500\] = 0.502: expected t_s = 0.501 = 501 \* t1_s"):
        sinsalign.align_increments(path, t2, a, v)
    a2 = a.copy()
    a2[7, 2] = np.nan
    with pytest.raises(ValueError, match=r"^dtheta_rad\[7, 2\] = nan: must be finite \(rad, row 8\)"):
        sinsalign.align_increments(path, t, a2, v)
    # only real numbers: never a silent cast of strings, booleans, complex or objects (F6)
    with pytest.raises(ValueError, match=r"t_s has dtype <U1: expected real numbers"):
        sinsalign.align_increments(path, ["x"] * len(t), a, v)
    with pytest.raises(ValueError, match=r"dtheta_rad has dtype bool: expected real numbers"):
        sinsalign.align_increments(path, t, a > 0, v)
    with pytest.raises(ValueError, match=r"dv_mps has dtype complex128: expected real numbers"):
        sinsalign.align_increments(path, t, a, v + 0j)
    with pytest.raises(ValueError, match=r"dv_mps has dtype object: expected real numbers"):
        sinsalign.align_increments(path, t, a, v.astype(object))
    with pytest.raises(ValueError, match=r"t_s has dtype \|S5: expected real numbers"):
        sinsalign.align_increments(path, t.astype("S5"), a, v)


def test_align_increments_reads_a_copy_of_the_arrays(logged):
    """The call runs without the GIL: another thread that rewrites the caller's arrays meanwhile
    changes nothing, because they were copied (with the GIL held) before (F6). The rewriting
    flips the gyros' sign back and forth, so a call that read the live arrays would see a mix
    of both; a copy is one or the other, whenever it was taken."""
    import threading
    path, d, _ = logged
    s = sinsalign.simulate(d, seed=11)

    def outcome(dth):
        try:
            return sinsalign.align_increments(path, s["t_s"], dth, s["dv_mps"])["filter"]
        except ValueError as e:
            return str(e)

    either = (outcome(s["dtheta_rad"]), outcome(-s["dtheta_rad"]))
    dth = s["dtheta_rad"].copy()
    out = {}
    worker = threading.Thread(target=lambda: out.update(r=outcome(dth)))
    worker.start()
    flips = 0
    while worker.is_alive():
        dth *= -1.0
        flips += 1
    worker.join()
    assert flips > 0
    assert out["r"] in either


def test_align_increments_honours_imu_axes(logged, tmp_path):
    """Arrays in the IMU's own axes with the scenario's [imu] axes give the body-axes answer
    (issue 21, F7): body x1 = -imu y, y1 = imu x, z1 = imu z, so imu x = y1, imu y = -x1."""
    path, d, log = logged
    t, dth, dv = read_log(log)
    body = sinsalign.align_increments(d, t, dth, dv)
    to_imu = lambda a: np.column_stack([a[:, 1], -a[:, 0], a[:, 2]])  # noqa: E731
    mapped = {**d, "imu": {"axes": ["-y", "x", "z"]}}
    got = sinsalign.align_increments(mapped, t, to_imu(dth), to_imu(dv))
    assert_same(got["filter"]["alpha_arcmin"], body["filter"]["alpha_arcmin"], 1e-12)
    with pytest.raises(ValueError, match=r"rows = \"rates\""):
        sinsalign.align_increments({**mapped, "imu": {"axes": ["-y", "x", "z"], "rows": "rates"}},
                                   t, to_imu(dth), to_imu(dv))
