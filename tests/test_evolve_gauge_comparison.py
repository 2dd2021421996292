"""The pressure gauges side by side (tether.evolve.gauge_comparison), on small cases: a short
run from the prolate spheroid at (0.93, 100) and the pear (0.93, 20) on N = 64."""
import numpy as np
import pytest

from tether.cli.main import main as tether_main
from tether.evolve import gauge_comparison as gc

from helpers import short_grid_run


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("gauges")
    run, pear = d / "run.h5", d / "pear.h5"
    short_grid_run(run, "0.006", ["--snapshots", "0,0.002,0.004,0.006"])
    assert tether_main(["steady", "--delta", "0.93", "--bo", "20", "--quiet", "--threads",
                        "1", "--out", str(pear)]) == 0
    return run, pear


def test_helpers():
    assert gc.complex_pair(np.complex128(1.5 - 2j)) == [1.5, -2.0]
    assert gc.format_eigenvalue([-0.55922, 0.0]) == "-0.5592"
    assert gc.format_eigenvalue([-3.0, -0.25]) == "-3 +- 0.25i"


def test_every_gauge_gives_the_same_velocity_but_another_w(files):
    run, _ = files
    lines = []
    rows = gc.trajectory(str(run), ("rear", "none", "fit"), lines.append)
    assert [r["time"] for r in rows] == [0.004] * 3 + [0.006] * 3   # from t = 0.004 on
    assert len(lines) == len(rows) and lines[0].startswith("t = 0.004 N = 64 rear: W ")
    # S[n] = 0: the gauges' velocities agree to rounding (measured <= 5e-15) ...
    assert max(r["velocity_change"] for r in rows) < 1e-12
    # ... while W's largest real part moves (measured 6.5 rear, 8.1 none, 9.3 fit)
    w = {r["gauge"]: r["W"]["eigenvalues"][0][0] for r in rows[:3]}
    assert w["rear"] < w["none"] < w["fit"]
    for r in rows:
        assert r["normal_traction"][0] <= r["normal_traction_poles"][0] <= \
            r["normal_traction"][1]


def test_state_spectra_of_the_pear(files):
    _, pear = files
    rear = gc.state_spectra(str(pear), 64, "rear")
    none = gc.state_spectra(str(pear), 64, "none")
    assert len(rear["eigenvalues"]) == 6 and rear["neutral"] < 1e-4   # measured 7e-6
    assert rear["comoving"] < 1e-8                                     # a stationary state
    # the gauge changes the grid's defect of S[n] = 0 along the slowest mode (measured
    # -0.56 rear, -0.16 none) but not the next ones (2e-5 relative)
    assert rear["eigenvalues"][1][0] == pytest.approx(none["eigenvalues"][1][0], rel=1e-4)
    assert rear["eigenvalues"][2][0] == pytest.approx(none["eigenvalues"][2][0], rel=1e-4)
    assert all(x[0] < 0 for x in rear["eigenvalues"])
    w_only = gc.state_spectra(str(pear), 64, "rear", full_spectrum=False)
    assert "eigenvalues" not in w_only and w_only["velocity"] == pytest.approx(
        rear["velocity"], rel=1e-12)


def test_the_displaced_pear_relaxes(files):
    _, pear = files
    res = gc.pear_relaxation(str(pear), "rear", 36, t_end=1.0,
                             windows=((0.2, 0.5), (0.5, 1.0)))
    assert res["windows"] == [[0.2, 0.5], [0.5, 1.0]] and res["steps"] > 0
    # sigma decays (measured rates -2.9 and -2.6, sigma 3.1e-3 -> 3.0e-4)
    assert all(rate < 0 for rate in res["sigma_rates"]) and res["sigma"][1] < res["sigma"][0]
    page = gc.markdown(dict(version="v", gauges=["rear"], trajectory=[], states=[],
                            pear=[res]))
    assert page.startswith("# The pressure gauges side by side")
    assert "| rear | 36 | -0.5592, -2.561 | " in page
