"""Checks of the workflow's configuration (config/*.yaml), before any rule runs.

The Snakefile calls :func:`check_config` on the merged configuration: first the JSON schema
(config/schema.yaml: types and keys), then what a schema cannot say: every case is a valid
(Delta, Bo), a continuation chain is solved in increasing Bo so its Bond numbers must be
strictly increasing, no state is listed twice, the states the figures need are in the
chains, and a configuration given on the command line names a run of its own (so that it
cannot write into the run directory of config/config.yaml).  Every failure is a
:class:`ConfigError` whose message names the key and the accepted values.

Then, before Snakemake builds its DAG, the run directory must be writable
(:func:`check_run_directory`) and the cached HDF5 outputs that rules read (stationary states,
time-dependent runs and their checkpoints) must be whole: :func:`set_aside_unusable` moves a
damaged file, or one of another format version, to ``<name>.damaged`` (``.other-format``)
so that Snakemake computes it again, with what depends on it, and reports each in one line.
"""
import os
from pathlib import Path

import jsonschema
import yaml

from .atomic import writability_problem
from .scene import check_case as scene_check_case

DEFAULT_CONFIG = "config/config.yaml"


class ConfigError(ValueError):
    """A configuration the workflow refuses; the message names the key."""


def spell(x):
    """Canonical spelling of a parameter in file names and keys (0.93, 304, 1.1)."""
    return f"{float(x):g}"


def state_name(delta, bo):
    """File stem of the state at (delta, bo): d<delta>/bo<bo>, canonical spelling."""
    return f"d{spell(delta)}/bo{spell(bo)}"


def _where(error):
    return "config" + "".join(f"[{p!r}]" if isinstance(p, str) else f"[{p}]"
                              for p in error.absolute_path)


def check_schema(config, schema_path):
    schema = yaml.safe_load(Path(schema_path).read_text())
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        raise ConfigError("; ".join(f"{_where(e)}: {e.message}" for e in errors[:5]))


def check_chains(config, check_case=scene_check_case):
    """Bond numbers strictly increasing per chain, one chain per Delta, valid cases
    (``check_case(delta, bo)`` raises ValueError naming the parameter)."""
    seen = {}
    for i, chain in enumerate(config["chains"]):
        delta, bos = chain["delta"], chain["bo"]
        key = spell(delta)
        if key in seen:
            raise ConfigError(f"config['chains'][{i}]: Delta = {delta} is already the excess "
                              f"area of chains[{seen[key]}]; list each Delta once (a "
                              "duplicate state)")
        seen[key] = i
        spelled = [spell(b) for b in bos]
        for a, b, sa, sb in zip(bos[:-1], bos[1:], spelled[:-1], spelled[1:]):
            if sa == sb:
                raise ConfigError(f"config['chains'][{i}]['bo']: Bo = {b} is listed twice "
                                  f"for Delta = {delta} (a duplicate state)")
            if not b > a:
                raise ConfigError(f"config['chains'][{i}]['bo'] must be strictly increasing "
                                  f"(a chain is continued in this order); got {bos}")
        for b in bos:
            try:
                check_case(delta, b)
            except ValueError as exc:
                raise ConfigError(f"config['chains'][{i}]: {exc}") from None


def _states(config):
    return {state_name(c["delta"], b) for c in config["chains"] for b in c["bo"]}


def check_figure_states(config):
    """The states of Figs. 1-3 must be computed by some chain."""
    have = _states(config)
    need = [("fig2", config["fig2"]["delta"], b) for b in config["fig2"]["bo"]]
    need.append(("fig3.top", config["fig3"]["top"]["delta"], config["fig3"]["top"]["bo"]))
    need += [("fig3.bottom", d, config["fig3"]["bottom"]["bo"])
             for d in config["fig3"]["bottom"]["delta"]]
    if config["fig1"]["enabled"]:
        need.append(("fig1", config["fig1"]["delta"], config["fig1"]["bo"]))
    for key, d, b in need:
        if state_name(d, b) not in have:
            raise ConfigError(f"config[{key!r}] needs the state (Delta, Bo) = ({d:g}, {b:g}), "
                              "which no chain in config['chains'] lists")


def check_range_states(config):
    """The states the range's stall study reads must be computed by some chain."""
    study = config.get("range", {}).get("stall_study")
    if not study:
        return
    have = _states(config)
    for b in study["bo"]:
        if state_name(study["delta"], b) not in have:
            raise ConfigError(f"config['range']['stall_study'] needs the state (Delta, Bo) = "
                              f"({study['delta']:g}, {b:g}), which no chain in "
                              "config['chains'] lists")


def check_run_name(config, overrides, default_config=DEFAULT_CONFIG):
    """A configuration from the command line must name its own run."""
    if not overrides:
        return
    default_run = yaml.safe_load(Path(default_config).read_text()).get("run")
    if "run" not in overrides or overrides["run"] == default_run:
        raise ConfigError(
            f"config['run']: a configuration given on the command line (--configfile or "
            f"--config) must set its own run name, different from {default_run!r}, so that "
            f"it cannot write into data/{default_run}/ (the run of {default_config}); "
            f"got {overrides.get('run')!r}")


def check_config(config, schema_path, overrides=None, check_case=scene_check_case,
                 default_config=DEFAULT_CONFIG):
    """Raise :class:`ConfigError` unless the merged ``config`` is one the workflow runs."""
    check_schema(config, schema_path)
    check_chains(config, check_case)
    check_figure_states(config)
    check_range_states(config)
    check_run_name(config, overrides, default_config)


def check_run_directory(run_dir, key="config['run']"):
    """Raise :class:`ConfigError` unless files can be created in ``run_dir`` (it, or the
    nearest directory above it that exists, is a writable directory).  Creates nothing:
    the probe file is removed at once."""
    run_dir = Path(run_dir)
    what = (f"{key}: the run directory {run_dir} must be a writable directory (choose "
            "another run name or make it writable)")
    if run_dir.exists() and not run_dir.is_dir():
        raise ConfigError(f"{what}; {run_dir} is not a directory")
    problem = writability_problem(run_dir)
    if problem:
        raise ConfigError(f"{what}; {problem}")


#: suffix of a cached output set aside, by the start of its problem's description
SET_ASIDE = (("written by another version", ".other-format"),)


def set_aside_unusable(paths, problem):
    """Move every existing file of ``paths`` that ``problem(path)`` finds unusable (a
    reason, else ``None``; e.g. :func:`tether.steady.files.state_problem`) out of the way,
    to ``<name>.damaged`` (or ``.other-format``), so that the workflow computes it again;
    returns one line per file set aside, naming the file, what is wrong and what happens."""
    lines = []
    for path in paths:
        path = Path(path)
        if not path.is_file():
            continue
        why = problem(path)
        if not why:
            continue
        suffix = next((s for start, s in SET_ASIDE if why.startswith(start)), ".damaged")
        aside = path.with_name(path.name + suffix)
        try:
            os.replace(path, aside)
        except FileNotFoundError:       # set aside by another process meanwhile
            continue
        lines.append(f"cached output {path} is unusable ({why}): moved to {aside.name}; "
                     "this run computes it again, and what depends on it (delete the "
                     f"{suffix[1:]} copy when you no longer need it)")
    return lines
