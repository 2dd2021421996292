"""The summary of a run toward rest (tether.analysis.rest) on a synthetic exponential
approach whose answers are known."""
import numpy as np
import pytest

from tether.analysis import rest


def history(tau=50.0, t_end=500.0):
    t = np.concatenate([np.linspace(1.0, 10.0, 30), np.geomspace(10.0, t_end, 60)[1:]])
    gap = 0.05 * np.exp(-(t - 1.0) / tau)
    return dict(time=t, velocity=-90.0 * (1.0 + gap), shape_rate=0.3 * gap,
                comoving=2.0 * gap, dt=np.gradient(t), area_rel_error=np.zeros_like(t),
                volume_rel_error=np.zeros_like(t))


def test_closing_in_recovers_the_e_folding_time():
    out = rest.closing_in(history(), -90.0, tau=50.0)
    for k in ("velocity_gap_efold", "shape_rate_efold", "comoving_efold"):
        assert out[k] == pytest.approx(50.0, rel=1e-9)
    assert abs(out["velocity_gap_efold_vs_tau"]) < 1e-9


def test_end_state_targets():
    steady = {k: 1.0 for k in rest.TARGETS}
    run = dict(steady, velocity=1.0 + 2e-5, tether_radius=1.0 + 5e-5)
    rows = {r["quantity"]: r for r in rest.end_state(run, steady)}
    assert not rows["velocity"]["met"] and rows["tether_radius"]["met"]
    assert rows["velocity"]["relative_difference"] == pytest.approx(2e-5, rel=1e-6)


def test_steps_reports_the_step_at_given_times_and_medians_by_decade():
    h = history()
    out = rest.steps(h)
    assert out["count"] == len(h["time"])
    assert set(out["at"]) == {"1.1", "2", "5", "10", "20", "50", "100"}
    assert [m["t_to"] for m in out["medians"]][:3] == [2.0, 10.0, 100.0]
    assert sum(m["steps"] for m in out["medians"]) == len(h["time"]) - 1


def test_overlap_compares_the_velocity_at_the_other_runs_end():
    h = history()
    other_hist = dict(time=h["time"][:20], velocity=h["velocity"][:20] * (1 + 1e-6))
    other = dict(final_time=float(h["time"][19]), velocity=float(other_hist["velocity"][-1]),
                 steps=20)
    out = rest.overlap(h, other, other_hist)
    assert out["relative_difference"] == pytest.approx(1e-6, rel=1e-3)
    assert out["max_relative_difference"] == pytest.approx(1e-6, rel=1e-3)
    assert out["steps_to_time"] == 20


def test_the_page_says_where_the_run_ended_and_what_it_met():
    h = history()
    status = dict(delta=0.97, bo=490.0, final_time=500.0, stationary=True, steps=88,
                  rejected_steps=2, comoving=1e-9, shape_rate=1e-6, area_drift=1e-12,
                  volume_drift=2e-12, stationarity=dict(stat_tol=3e-9, stat_rate=3e-6,
                                                        stat_steps=3, tol=5e-6),
                  end_state=rest.end_state({k: 1.0 for k in rest.TARGETS},
                                           {k: 1.0 for k in rest.TARGETS}),
                  closing_in=rest.closing_in(h, -90.0, tau=50.0), steps_taken=rest.steps(h))
    page = rest.markdown(status)
    assert "the stationarity test fired" in page
    assert "| U | 1 | 1 | 0.0e+00 | 1e-05 | yes |" in page
    assert "e-folding time of abs(U / U_steady - 1) 50, the slowest mode's -1/lambda 50" in page
    assert f"after t = 20, {int(np.sum(h['time'] > 20))} steps" in page


def test_the_co_moving_velocity_is_relative_to_u_for_both_discretisations():
    assert rest.relative_comoving(dict(comoving=9.0, velocity=-90.0)) == pytest.approx(0.1)
    assert rest.relative_comoving(dict(comoving=0.5, velocity=-0.2)) == pytest.approx(0.5)
    assert rest.relative_comoving(dict(residual=1e-4, velocity=-90.0)) == 1e-4
