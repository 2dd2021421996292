"""The workflow's configuration checks (tether.workflow), table-driven, and the exit status
and the files of a Snakemake run on a refused configuration."""
import copy
import math

import pytest
import yaml

from tether.workflow import ConfigError, check_config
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
