"""The workflow's configuration checks (tether.workflow), table-driven, and the exit status
and the files of a Snakemake run on a refused configuration; the checks of the run
directory and of the cached outputs; the hard inputs of config/README.md's table "Hard inputs to
the workflow" (an unwritable run directory, a state the solver cannot reach)."""
import copy
import math
import os
import re
import shutil

import h5py
import pytest
import yaml

from tether.cli.main import main as tether_main
from tether.evolve.files import record_problem
from tether.steady.files import state_problem
from tether.workflow import ConfigError, check_config, check_run_directory, set_aside_unusable
from workflow_helpers import ROOT, snakemake, workflow_copy

SCHEMA = ROOT / "config" / "schema.yaml"
DEFAULT = ROOT / "config" / "config.yaml"
BASE = yaml.safe_load(DEFAULT.read_text())
CI = yaml.safe_load((ROOT / "config" / "ci.yaml").read_text())


def merged(**changes):
    cfg = copy.deepcopy(BASE)
    cfg.update(copy.deepcopy(CI))
    cfg.update(changes)
    return cfg


def chains(*pairs):
    return [{"delta": d, "bo": list(b)} for d, b in pairs]


CI_CHAINS = CI["chains"]
BAD = [
    # (description, config, words the message must contain)
    ("chain out of order", merged(chains=chains((0.93, [59, 500, 304]))
                                  + CI_CHAINS[:3] + CI_CHAINS[4:]),
     ["chains", "strictly increasing"]),
    ("duplicate state (same Bo spelt twice)",
     merged(chains=CI_CHAINS + chains((0.6, [350, 350.0]))), ["duplicate state", "350"]),
    ("duplicate chain", merged(chains=CI_CHAINS + chains((0.30, [1300]))),
     ["Delta = 0.3", "duplicate state"]),
    ("figure state missing", merged(fig2={"delta": 0.93, "bo": [59, 250]}),
     ["fig2", "(0.93, 250)"]),
    ("negative Delta", merged(chains=CI_CHAINS + chains((-0.5, [100]))),
     ["config['chains'][6]['delta']", "0"]),
    ("zero Delta", merged(chains=CI_CHAINS + chains((0, [100]))),
     ["config['chains'][6]['delta']"]),
    ("non-finite Bo", merged(chains=CI_CHAINS + chains((0.6, [math.nan]))),
     ["config['chains'][6]", "bo", "finite"]),
    ("string for Delta", merged(chains=CI_CHAINS + chains(("big", [100]))),
     ["config['chains'][6]['delta']", "'big'"]),
    ("empty chain", merged(chains=CI_CHAINS + chains((0.6, []))),
     ["config['chains'][6]['bo']"]),
    ("run name with a path", merged(run="../elsewhere"), ["config['run']", "does not match"]),
    ("unknown steady key", merged(steady={**CI["steady"], "speed": 3}),
     ["config['steady']", "speed"]),
    ("too few panels", merged(steady={**CI["steady"], "max_panels": 4}),
     ["config['steady']['max_panels']", "12"]),
    ("absurd tolerance", merged(steady={**CI["steady"], "mesh_tol": 0.5}),
     ["config['steady']['mesh_tol']", "0.001"]),
    ("absurd Delta", merged(chains=CI_CHAINS + chains((50, [100]))),
     ["config['chains'][6]", "delta", "3.5"]),
    ("absurd Bo", merged(chains=CI_CHAINS + chains((0.6, [1e9]))),
     ["config['chains'][6]", "bo", "5000"]),
]


@pytest.mark.parametrize("what,cfg,words", BAD, ids=[b[0] for b in BAD])
def test_refused_configurations_name_the_key(what, cfg, words):
    with pytest.raises(ConfigError) as exc:
        check_config(cfg, SCHEMA, overrides={"run": cfg.get("run", "ci")},
                     default_config=DEFAULT)
    for w in words:
        assert w in str(exc.value), (what, str(exc.value))


def test_accepted_configurations():
    check_config(BASE, SCHEMA, overrides={}, default_config=DEFAULT)
    check_config(merged(), SCHEMA, overrides=CI, default_config=DEFAULT)


@pytest.mark.parametrize("overrides", [{"fit": {"bootstrap": 100}}, {"run": BASE["run"]}])
def test_a_command_line_configuration_needs_a_run_of_its_own(overrides):
    cfg = merged(run=overrides.get("run", BASE["run"]))
    with pytest.raises(ConfigError, match=r"config\['run'\].*own run name"):
        check_config(cfg, SCHEMA, overrides=overrides, default_config=DEFAULT)


@pytest.mark.slow
@pytest.mark.parametrize("config_text,words", [
    ("chains:\n  - {delta: 0.93, bo: [100, 59]}\nrun: bad\n", ["strictly increasing"]),
    ("fit: {bootstrap: 100, min_aspect_ratio: 5}\n", ["own run name"]),
], ids=["chain out of order", "no run name"])
def test_snakemake_refuses_with_status_2_and_writes_nothing(tmp_path, config_text, words):
    where = workflow_copy(tmp_path / "wf")
    (where / "bad.yaml").write_text(config_text)
    proc = snakemake(where, "--cores", "1", "--configfile", "bad.yaml")
    assert proc.returncode == 2, proc.stderr[-2000:]
    for w in words:
        assert w in proc.stderr
    assert not (where / "data").exists()


def test_run_directory_must_be_writable(tmp_path):
    check_run_directory(tmp_path / "data" / "ci")          # made later by Snakemake
    assert not (tmp_path / "data").exists()                # the check creates nothing
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match=r"config\['run'\].*file is not a directory"):
        check_run_directory(tmp_path / "file")
    with pytest.raises(ConfigError, match="is not a directory"):
        check_run_directory(tmp_path / "file" / "ci")
    locked = tmp_path / "locked"
    locked.symlink_to(UNWRITABLE)
    with pytest.raises(ConfigError, match=r"cannot create a file in .*locked \(Permission "):
        check_run_directory(locked / "ci")
    assert list(tmp_path.iterdir()) == [tmp_path / "file", locked]


# a directory in which nobody, root included, can create a file
UNWRITABLE = "/sys/kernel"


@pytest.fixture(scope="module")
def cached(tmp_path_factory):
    """A real state (Bo = 0) and a real run file (one step, stopped by the step cap)."""
    d = tmp_path_factory.mktemp("cached")
    assert tether_main(["steady", "--delta", "0.93", "--bo", "0", "--quiet", "--out",
                        str(d / "state.h5")]) == 0
    assert tether_main(["evolve", "--delta", "0.93", "--bo", "20", "--grid", "48",
                        "--t-end", "0.004", "--max-steps", "1", "--quiet", "--out",
                        str(d / "run.h5")]) == 4
    return d / "state.h5", d / "run.h5"


def test_damaged_cached_outputs_are_set_aside_in_one_line_each(cached, tmp_path):
    state, run = cached
    good = shutil.copy(state, tmp_path / "good.h5")
    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(state.read_bytes()[:2000])
    older = shutil.copy(state, tmp_path / "older.h5")
    with h5py.File(older, "r+") as f:
        f.attrs["format"] = "tether-steady-0"
    run_copy = shutil.copy(run, tmp_path / "run.h5")
    run_cut = tmp_path / "run_cut.h5"
    run_cut.write_bytes(run.read_bytes()[:2000])
    assert state_problem(good) is None and record_problem(run_copy) is None
    lines = (set_aside_unusable([good, truncated, older, tmp_path / "absent.h5"],
                                state_problem)
             + set_aside_unusable([run_copy, run_cut], record_problem))
    assert len(lines) == 3, lines
    for path, suffix, words in ((truncated, ".damaged", "truncated file: eof = 2000"),
                                (older, ".other-format", "another version of the format"),
                                (run_cut, ".damaged", "truncated file: eof = 2000")):
        line = next(ln for ln in lines if ln.startswith(f"cached output {path} "))
        assert words in line and f"moved to {path.name}{suffix}" in line, line
        assert "this run computes it again" in line and "\n" not in line
        assert not path.exists() and path.with_name(path.name + suffix).exists()
    assert good.exists() and run_copy.exists()
    # the whole line, as the workflow prints it (here for a file set aside twice)
    again = tmp_path / "truncated.h5.damaged"
    [line] = set_aside_unusable([good, again], state_problem)
    assert re.fullmatch(
        re.escape(f"cached output {again} is unusable (not a readable HDF5 file (Unable to "
                  "synchronously open file (truncated file: eof = 2000, sblock->base_addr = "
                  "0, stored_eof = ") + r"\d+" + re.escape(
            "))): moved to truncated.h5.damaged.damaged; this run computes it again, and what "
            "depends on it (delete the damaged copy when you no longer need it)"), line), line


def _small_config(where, text):
    (where / "hard.yaml").write_text(text)
    return ("--configfile", "hard.yaml")


SMALL = """
steady: {order: 16, mesh_tol: 1.0e-8, tol: 1.0e-8, max_panels: 16, bo_step: 40}
fig1: {enabled: false}
fig2: {delta: 0.93, bo: [59]}
fig3:
  top: {delta: 0.93, bo: 59}
  bottom: {bo: 59, delta: [0.93]}
fit: {min_aspect_ratio: 5, bootstrap: 100}
benchmarks:
  bie: {repeats: 1, quick: true}
"""


@pytest.mark.slow
def test_an_unwritable_run_directory_is_refused_with_status_2(tmp_path):
    where = workflow_copy(tmp_path / "wf")
    (where / "data").symlink_to(UNWRITABLE)
    config = _small_config(where, "run: hard\nchains:\n  - {delta: 0.93, bo: [59]}\n" + SMALL)
    proc = snakemake(where, "--cores", "1", *config)
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert ("config error: config['run']: the run directory data/hard must be a writable "
            "directory") in proc.stderr
    assert "(Permission denied)" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.slow
def test_a_state_the_solver_cannot_reach_stops_the_run_and_says_which(tmp_path):
    # the continuation from Bo = 59 to 304 at Delta = 0.93 needs more than max_panels = 16
    # panels near Bo = 300: tether steady exits with status 3 (as a stalled continuation)
    where = workflow_copy(tmp_path / "wf")
    config = _small_config(where, "run: hard\nchains:\n  - {delta: 0.93, bo: [59, 304]}\n"
                           + SMALL)
    proc = snakemake(where, "--cores", "2", *config)
    assert proc.returncode == 1, proc.stderr[-3000:]
    err = proc.stderr
    assert "returned non-zero exit status 3" in err
    line = next(ln for ln in err.splitlines() if ln.startswith("missing state "))
    assert line.startswith("missing state data/hard/states/d0.93/bo304.h5, needed by the "
                           "table, the fit and the figures: tether steady: no stationary "
                           "state written: "), line
    assert "max_panels=16" in line and "(log: data/hard/logs/steady/d0.93_bo304.log)" in line
    assert "Traceback" not in err
    # kept: the state that was computed (and whatever else finished before the failure)
    out = where / "data" / "hard"
    assert state_problem(out / "states" / "d0.93" / "bo59.h5") is None
    assert sorted(os.listdir(out / "states" / "d0.93")) == ["bo59.h5"]
    assert not (out / "tables" / "stationary.csv").exists()
