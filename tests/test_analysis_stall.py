"""The stall study's rows and page (tether.analysis.stall): exact cases for the branch's
smoothness and the crossing of mu = 1, the committed page re-rendered from its JSON, and
the rows of a tethered state continued from the suite's pear."""
import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from tether.analysis.measure import measure, profile_from_state
from tether.analysis.stall import conditioning, fixed_point_row, markdown, mode_responses, \
    probe_row, residual_against_mesh, smoothness, unit_crossing
from tether.bie.rigid import ResistanceOperator
from tether.steady.continuation import continuation
from tether.steady.stall import equilibrated_svd, thin_tether_settings
from tether.steady.state import SteadySettings, state_meridian

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "data" / "range" / "benchmarks" / "stall_diagnosis"


def test_the_committed_page_is_its_json_rendered():
    result = json.loads(PAGE.with_suffix(".json").read_text())
    assert markdown(result) == PAGE.with_suffix(".md").read_text()


def test_smoothness_of_a_quartic_branch_and_of_a_kink():
    bo = np.array([800.0, 850.0, 875.0, 890.0, 900.0, 910.0, 925.0, 950.0])
    x = (bo - 875.0) / 100.0
    rows = [dict(bo=b, velocity=-b * (1 + 0.1 * t + 0.02 * t ** 4),
                 tether_radius=0.006 - 0.001 * t + 3e-4 * t ** 3, tether_length=6 + t ** 2)
            for b, t in zip(bo, x)]
    out = smoothness(rows)
    assert list(out) == ["U/Bo", "r", "L"] and max(out.values()) < 1e-9
    rows[4]["tether_length"] += 1e-3                 # a kink at one state
    kinked = smoothness(rows)
    assert kinked["L"] > 1e-4 and kinked["r"] == out["r"]


def test_unit_crossing():
    assert unit_crossing([(800.0, 0.5), (900.0, 1.5)]) == 850.0
    assert unit_crossing([(800.0, 0.5), (850.0, 0.75), (900.0, 1.0)]) == 900.0
    assert unit_crossing([(800.0, 0.5), (900.0, 0.9)]) is None
    assert unit_crossing([(800.0, 1.5), (900.0, 0.5)]) is None      # only upward
    # two crossings: the last
    assert unit_crossing([(1.0, 0.5), (2.0, 1.5), (3.0, 0.5), (4.0, 1.0)]) == 4.0


@pytest.fixture(scope="module")
def tethered(pear_continuation):
    """(0.93, 200), continued from the suite's pear with the thin-tether settings: a
    tether of radius 0.086 (about 2 s)."""
    st, _ = pickle.loads(pear_continuation)
    out, _ = continuation(0.93, 200.0, seed=st, settings=thin_tether_settings(240),
                          bond_step=20.0, predictor="aligned")
    return out


def test_mode_responses_are_linear(tethered):
    op = ResistanceOperator(state_meridian(tethered.mesh, tethered.X))
    _, Vt = equilibrated_svd(op)
    small, large = (mode_responses(tethered, Vt, op.col_scale, amplitude=a)
                    for a in (1e-5, 2e-5))
    assert list(small) == ["response_mode1", "response_mode2"]
    for key in small:
        for q in ("U", "r", "R2"):
            assert np.isfinite(small[key][q]) and small[key][q] != 0
            assert large[key][q] == pytest.approx(small[key][q], rel=1e-3)


def test_conditioning_and_the_probe_row(tethered):
    m = measure(profile_from_state(tethered))
    assert m["has_tether"]
    row = probe_row(tethered)
    assert row["bo"] == 200.0 and row["tether_radius"] == m["tether_radius"]
    c = row["conditioning"]
    assert c == conditioning(tethered, m)                 # deterministic (seeded noise)
    assert c["cond"] == pytest.approx(1 / c["sigma_min"], rel=1e-12)
    assert 0 < c["sigma_min"] < c["sigma_2"] < 1
    assert c["r4_over_L"] == m["tether_radius"] ** 4 / m["tether_length"]
    # the near-null mode is the tube's pressure difference: sigma_min ~ r^4 / L
    assert 0.5 < c["sigma_min"] / c["r4_over_L"] < 2
    assert c["mode_normal_share"] > 0.99
    assert c["mode_mean_tn_daughter"] * c["mode_mean_tn_mother"] < 0
    assert c["noise_plain"] < 1e-11 and 0 <= c["noise_share_mode1_plain"] <= 1
    assert 0 < row["quadrature"]["split"]["t_n"] < 1e-8


def test_fixed_point_row(tethered):
    row = fixed_point_row(tethered, plain_too=True)
    assert row["bo"] == 200.0 and row["velocity"] == tethered.velocity
    assert 0 < row["mu"] < 1 and abs(row["mu_plain_traction"] - row["mu"]) < 0.05
    assert 0 < row["frozen_sigma_min"] < 1
    assert "mu_plain_traction" not in fixed_point_row(tethered)


def test_residual_against_mesh(tethered):
    rows = residual_against_mesh(tethered, (1e-9, 1e-11), SteadySettings())
    assert [r["mesh_tol"] for r in rows] == [1e-9, 1e-11]
    assert rows[0]["panels"] <= rows[1]["panels"]
    assert rows[1]["residual"] < 1e-6
    assert rows[1]["velocity"] == pytest.approx(rows[0]["velocity"], rel=1e-7)
    assert rows[1]["tether_radius"] == pytest.approx(rows[0]["tether_radius"], rel=1e-6)
