"""Bad input to the command line, tried wholesale: every case exits with status 2, one
message naming the option and its accepted range, and nothing written (no output file, no
temporary, no checkpoint) -- checked before any computation starts."""
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

from tether.cli.main import attach_negative_numbers, main
from tether.surface.meridian import MeridianError
from tether.surface.shapes import MAX_ASPECT_RATIO, spheroid

# a 1x1 PNG (the bytes of a real image file, not an HDF5 file)
PNG = bytes.fromhex(
    "89504e470d0a1a0a0000000d4948445200000001000000010806000000"
    "1f15c4890000000d49444154789c6360000002000154a24f5d0000000049454e44ae426082")

DRAG = ["drag", "--axial", "2", "--equatorial", "1"]
STEADY = ["steady", "--delta", "0.93", "--bo", "10", "--out", "{out}", "--quiet"]
PANELS = ["evolve", "--discretisation", "panels", "--delta", "0.93", "--bo", "20", "--t-end",
          "0.004", "--out", "{out}", "--quiet"]
EVOLVE = ["evolve", "--delta", "0.93", "--bo", "20", "--t-end", "0.004", "--grid", "48",
          "--out", "{out}", "--quiet"]

R_DELTA, R_BO = "(0, 3.5]", "[0, 5000]"
R_AXIS, R_ASPECT = "[1e-06, 1e+06]", "[1, 200]"
R_THREADS = "[1, 1024]"
OUT_WORDS = ("--out", "writable directory")
SEED_WORDS = ("--seed", "written by tether steady")
INITIAL_WORDS = ("--initial", "'prolate' or an HDF5 file written by tether steady or "
                 "tether evolve")


def _opt(base, option, value):
    """``base`` with ``option`` set to ``value`` (replaced if present, else appended)."""
    argv = list(base)
    if option in argv:
        argv[argv.index(option) + 1] = value
    else:
        argv += [option, value]
    return argv


def _numbers(base, option, values, words):
    return [(f"{base[0]} {option} {v}", _opt(base, option, v), words) for v in values]


NON_FINITE = ["nan", "inf", "-inf"]
CASES = (
    # ---------------------------------------------------------------- tether drag
    _numbers(DRAG, "--axial", NON_FINITE + ["-1", "0", "1e300", "1e-300", "x", ""],
             ("--axial", R_AXIS))
    + _numbers(DRAG, "--equatorial", NON_FINITE + ["-1", "0", "1e7", "one"],
               ("--equatorial", R_AXIS))
    + [("drag --axial 1e300 --equatorial 1", ["drag", "--axial", "1e300", "--equatorial", "1"],
        ("--axial", R_AXIS)),
       ("drag aspect ratio 1e6", ["drag", "--axial", "1e3", "--equatorial", "1e-3"],
        ("--axial / --equatorial", "aspect ratio", R_ASPECT)),
       ("drag aspect ratio 201 (prolate)", ["drag", "--axial", "201", "--equatorial", "1"],
        ("aspect ratio", R_ASPECT)),
       ("drag aspect ratio 300 (oblate)", ["drag", "--axial", "1", "--equatorial", "300"],
        ("aspect ratio", R_ASPECT))]
    + _numbers(DRAG, "--panels", ["1", "0", "-3", "129", "1e3", "2.5", "nan", "x"],
               ("--panels", "[2, 128]"))
    + _numbers(DRAG, "--order", ["1", "4", "33", "1000", "16.0", "x"], ("--order", "[5, 32]"))
    + _numbers(DRAG, "--threads", ["0", "-1", "1025", "1.5", "x"], ("--threads", R_THREADS))
    # ---------------------------------------------------------------- tether steady
    + _numbers(STEADY, "--delta", NON_FINITE + ["-0.5", "0", "-0", "50", "3.5001", "4", "x", ""],
               ("--delta", R_DELTA))
    + _numbers(STEADY, "--bo", NON_FINITE + ["-1", "-1e-300", "1e9", "5000.5", "ten"],
               ("--bo", R_BO))
    + _numbers(STEADY, "--bo-step", NON_FINITE + ["0", "-20", "1e9", "x"],
               ("--bo-step", "(0, 5000]"))
    + _numbers(STEADY, "--order", ["1", "5", "33", "1e9", "x"], ("--order", "[6, 32]"))
    + _numbers(STEADY, "--tol", NON_FINITE + ["0", "-1e-9", "1e-20", "0.5", "x"],
               ("--tol", "[1e-16, 0.001]"))
    + _numbers(STEADY, "--mesh-tol", NON_FINITE + ["0", "-1", "1e-300", "1", "x"],
               ("--mesh-tol", "[1e-16, 0.001]"))
    + _numbers(STEADY, "--max-panels", ["1", "4", "11", "1001", "1e9", "x"],
               ("--max-panels", "[12, 1000]"))
    + _numbers(STEADY, "--max-bo-step", NON_FINITE + ["0", "-5", "5001", "x"],
               ("--max-bo-step", "(0, 5000]"))
    + _numbers(STEADY, "--max-bo-step-fraction", NON_FINITE + ["0", "-0.1", "1.5", "x"],
               ("--max-bo-step-fraction", "(0, 1]"))
    + _numbers(STEADY, "--residual-target", NON_FINITE + ["0", "-1", "1", "x"],
               ("--residual-target", "[1e-16, 0.001]"))
    + [("steady --residual-target without --path-mesh-tol",
        _opt(STEADY, "--residual-target", "1e-9"), ("--residual-target", "--path-mesh-tol")),
       ("steady --residual-target, --path-mesh-tol equal to --mesh-tol",
        _opt(STEADY, "--residual-target", "1e-9") + ["--path-mesh-tol", "1e-10"],
        ("--residual-target", "--path-mesh-tol"))]
    + _numbers(STEADY, "--path-mesh-tol", NON_FINITE + ["0", "-1", "1e-300", "1", "x"],
               ("--path-mesh-tol", "[1e-16, 0.001]"))
    + _numbers(STEADY, "--predictor", ["tangent", ""], ("--predictor", "secant", "aligned"))
    + _numbers(STEADY, "--threads", ["0", "100000"], ("--threads", R_THREADS))
    + _numbers(STEADY, "--seed", ["{txt}", "{png}", "{evolve}", "{other_h5}", "{missing}",
                                  "{dir}"], SEED_WORDS)
    + [("steady --seed a state of another --order", _opt(STEADY, "--seed", "{steady}")
        + ["--order", "8"], ("--seed has 16 nodes per panel but --order is 8",)),
       ("steady --seed a state at Delta = 50", _opt(STEADY, "--seed", "{steady_d50}"),
        SEED_WORDS + ("(50.0, 0.0)", f"{R_DELTA} x {R_BO}"))]
    + _numbers(STEADY, "--out", ["/proc/x.h5", "{txt}/x.h5", "{txt}/sub/x.h5", "{dir}"],
               OUT_WORDS)
    + [("steady without --bo", ["steady", "--delta", "0.93", "--out", "{out}"], ("--bo",))]
    # ---------------------------------------------------------------- tether evolve
    + _numbers(EVOLVE, "--delta", NON_FINITE + ["-1", "0", "50", "x"], ("--delta", R_DELTA))
    + _numbers(EVOLVE, "--bo", NON_FINITE + ["-20", "1e9", "x"], ("--bo", R_BO))
    + _numbers(EVOLVE, "--t-end", NON_FINITE + ["0", "-1", "1e9", "x"],
               ("--t-end", "(0, 1e+06]"))
    + _numbers(EVOLVE, "--tol", NON_FINITE + ["0", "-1e-6", "1e-12", "1", "x"],
               ("--tol", "[1e-10, 0.01]"))
    + _numbers(EVOLVE, "--stat-tol", ["nan", "0", "-1", "2"], ("--stat-tol", "(0, 1]"))
    + _numbers(EVOLVE, "--stat-rate", ["inf", "0", "-1e-3", "5"], ("--stat-rate", "(0, 1]"))
    + _numbers(EVOLVE, "--grid", ["0", "8", "20", "4104", "1e9", "48.0", "x"],
               ("--grid", "[16, 4096], a multiple of 8"))
    + [("evolve --grid above --max-grid", _opt(EVOLVE, "--grid", "1024"),
        ("--grid", "at most --max-grid (640)"))]
    + _numbers(EVOLVE, "--max-grid", ["8", "-1", "5000", "x"], ("--max-grid", "[16, 4096]"))
    + _numbers(EVOLVE, "--dt-max", NON_FINITE + ["0", "-1e-3", "2"], ("--dt-max", "(0, 1]"))
    + _numbers(EVOLVE, "--filter-order", ["-1", "101", "16.5"], ("--filter-order", "[0, 100]"))
    + _numbers(EVOLVE, "--scheme", ["ros3", "ROS2", "", "rk4"], ("--scheme", "ros2", "ros34pw2"))
    + _numbers(EVOLVE, "--deflate-every", ["-1", "2000000000", "2.5", "x"],
               ("--deflate-every", "[0, 1000000000]"))
    + _numbers(EVOLVE, "--max-steps", ["0", "-5", "2000000000", "x"],
               ("--max-steps", "[1, 1000000000]"))
    + _numbers(EVOLVE, "--max-wall", NON_FINITE + ["0", "-1", "1e10"],
               ("--max-wall", "(0, 1e+09]"))
    + _numbers(EVOLVE, "--checkpoint-seconds", NON_FINITE + ["0", "-60", "x"],
               ("--checkpoint-seconds", "(0, 1e+09]"))
    + _numbers(EVOLVE, "--snapshots", ["a,b", "-1", "0,nan", "0,inf", "0,1e9", ","],
               ("--snapshots", "[0, 1e+06]"))
    + _numbers(EVOLVE, "--threads", ["0", "x"], ("--threads", R_THREADS))
    + _numbers(EVOLVE, "--initial", ["{txt}", "{png}", "{other_h5}", "{missing}", "{dir}"],
               INITIAL_WORDS)
    + _numbers(EVOLVE, "--out", ["/proc/x.h5", "{txt}/x.h5", "{dir}"], OUT_WORDS)
    + _numbers(PANELS, "--mesh-tol", NON_FINITE + ["0", "1e-14", "1e-3", "x"],
               ("--mesh-tol", "[1e-13, 0.0001]"))
    + _numbers(PANELS, "--max-panels", ["3", "2001", "10.5", "x"], ("--max-panels", "[4, 2000]"))
    + _numbers(PANELS, "--max-order", ["0", "6", "2.5", "x"], ("--max-order", "[1, 5]"))
    + _numbers(PANELS, "--dt-max", NON_FINITE + ["0", "2e6"], ("--dt-max", "(0, 1e+06]"))
    + [(f"evolve panels with {opt}", _opt(PANELS, opt, value), (opt, "--discretisation grid"))
       for opt, value in (("--grid", "64"), ("--max-grid", "640"), ("--filter-order", "16"),
                          ("--scheme", "ros2"), ("--deflate-every", "5"),
                          ("--pressure-gauge", "rear"))]
    + _numbers(EVOLVE, "--discretisation", ["fourier", "", "Panels"],
               ("--discretisation", "grid", "panels"))
)


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Files of the wrong kinds: a text file, a PNG, an HDF5 file of no tether format, a
    directory, a missing path, and a real (incomplete) tether evolve file."""
    d = tmp_path_factory.mktemp("inputs")
    (d / "notes.txt").write_text("Delta = 0.93, Bo = 10\n")
    (d / "image.png").write_bytes(PNG)
    with h5py.File(d / "other.h5", "w") as f:
        f.attrs["format"] = "something-else"
        f.create_dataset("r", data=[0.0, 1.0])
    (d / "a_directory").mkdir()
    evolve_file = d / "run.h5"
    # one step of a cheap run, stopped by the step cap: exit 4, a complete-format file
    assert main(EVOLVE[:-3] + ["--out", str(evolve_file), "--max-steps", "1", "--quiet"]) == 4
    # a real tether steady state (the cheapest: Bo = 0), and a copy claiming Delta = 50
    steady_file = d / "state.h5"
    assert main(["steady", "--delta", "0.93", "--bo", "0", "--quiet", "--out",
                 str(steady_file)]) == 0
    shutil.copyfile(steady_file, d / "state_d50.h5")
    with h5py.File(d / "state_d50.h5", "r+") as f:
        f.attrs["delta"] = 50.0
    return dict(txt=d / "notes.txt", png=d / "image.png", other_h5=d / "other.h5",
                dir=d / "a_directory", missing=d / "no_such_file.h5", evolve=evolve_file,
                steady=steady_file, steady_d50=d / "state_d50.h5")


def _tree(*dirs):
    return {str(p): p.stat().st_size if p.is_file() else None
            for d in dirs for p in sorted(Path(d).rglob("*"))}


def _fill(argv, inputs, out):
    names = dict(inputs, out=out)
    return [a.format(**{k: str(v) for k, v in names.items()}) for a in argv]


def _run_in_process(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:     # argparse's errors
        code = exc.code
    return code, capsys.readouterr().err


@pytest.mark.parametrize("label, argv, words", CASES, ids=[c[0] for c in CASES])
def test_bad_input_exits_2_names_the_option_and_range_writes_nothing(
        label, argv, words, inputs, tmp_path, capsys):
    work = tmp_path / "work"
    work.mkdir()
    out = work / "out.h5"
    argv = _fill(argv, inputs, out)
    before = _tree(tmp_path, inputs["txt"].parent)
    code, err = _run_in_process(argv, capsys)
    assert code == 2, (label, code, err)
    for w in words:
        assert w in err, (label, w, err)
    assert "Traceback" not in err
    assert len(err.strip().splitlines()[-1]) < 400      # one readable line, not a dump
    assert _tree(tmp_path, inputs["txt"].parent) == before, label
    assert not Path("/proc/x.h5").exists()


SUBPROCESS_CASES = [
    (["drag", "--axial", "1e300", "--equatorial", "1"], ("--axial", R_AXIS)),
    (["drag", "--axial", "300", "--equatorial", "1"], ("aspect ratio", R_ASPECT)),
    (["steady", "--delta", "50", "--bo", "10", "--out", "{out}"], ("--delta", R_DELTA)),
    (["steady", "--delta", "0.93", "--bo", "1e9", "--out", "{out}"], ("--bo", R_BO)),
    (["steady", "--delta", "0.93", "--bo", "10", "--seed", "{png}", "--out", "{out}"],
     SEED_WORDS),
    (EVOLVE[:-3] + ["--out", "/proc/x.h5"], OUT_WORDS),
    (EVOLVE[:-3] + ["--initial", "{txt}", "--out", "{out}"], INITIAL_WORDS),
]


@pytest.mark.parametrize("argv, words", SUBPROCESS_CASES,
                         ids=[" ".join(c[0][:3]) for c in SUBPROCESS_CASES])
def test_console_script_exit_status(argv, words, inputs, tmp_path):
    # the installed entry point, as a user or the workflow calls it
    exe = shutil.which("tether") or str(Path(sys.executable).parent / "tether")
    out = tmp_path / "out.h5"
    proc = subprocess.run([exe, *_fill(argv, inputs, out)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2, proc.stderr
    for w in words:
        assert w in proc.stderr
    assert "Traceback" not in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_range_ends_are_accepted_by_drag():
    from tether.cli.drag import check_aspect_ratio

    check_aspect_ratio(1e-6, 2e-4)       # 200 up to round-off: the end of the range
    check_aspect_ratio(200.0, 1.0)
    with pytest.raises(ValueError, match=r"aspect ratio max/min must be in \[1, 200\]"):
        check_aspect_ratio(1.0, 200.001)


def test_negative_numbers_in_exponent_form_reach_the_range_check():
    # argparse alone reads "-1e-9" and "-inf" as options ("expected one argument")
    assert attach_negative_numbers(["steady", "--bo", "-1e-9", "--tol", "-inf", "--quiet"]) \
        == ["steady", "--bo=-1e-9", "--tol=-inf", "--quiet"]
    assert attach_negative_numbers(["drag", "--axial", "-1"]) == ["drag", "--axial=-1"]


def test_spheroid_builder_refuses_aspect_ratios_it_cannot_mesh():
    # measured: the graded meridian builds at aspect ratio 1e6 and fails to join at 1e8
    assert spheroid(1.0, 1.0 / MAX_ASPECT_RATIO).n_panels > 8
    for a, b in ((1e300, 1.0), (1.0, 1e-8)):
        with pytest.raises(MeridianError, match=r"aspect ratio .* must be in \[1, 1e\+06\]"):
            spheroid(a, b)


def test_max_panels_minimum_is_the_first_mesh():
    from tether.cli.steady import MAX_PANELS_MIN
    from tether.steady.state import SteadySettings

    assert MAX_PANELS_MIN == SteadySettings().initial_panels
