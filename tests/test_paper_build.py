"""The write-up's sentences read their numbers from the run's files (paper/build.py)."""
import importlib.util

from workflow_helpers import ROOT


def build_module():
    spec = importlib.util.spec_from_file_location("paper_build", ROOT / "paper" / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_fig1_paragraph_quotes_the_grid_runs_final_measurements():
    build = build_module()
    ev = dict(delta=0.97, bo=490.0, settings='{"scheme": "ros34pw2"}', final_time=1.0,
              has_tether=True, aspect_ratio=55.66, tether_radius=0.019384, velocity=-99.852)
    text = build.fig1_paragraph(ev, -99.85)
    assert "Here: at t = 1 the grid run has a tether of L/(2r) = 55.7 (r = 0.0194)." in text
    text = build.fig1_paragraph(dict(ev, has_tether=False, final_time=0.04), -99.85)
    assert "Here: at t = 0.04 the grid run has no tether yet." in text
