"""config/schema.yaml describes every key it defines, and defines every key the shipped
configurations use."""
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "config" / "schema.yaml").read_text())
CONFIGS = ("config.yaml", "ci.yaml", "range.yaml")


def properties(node, prefix=""):
    """(dotted key, its schema) of every property under ``node``, through arrays' items."""
    for key, sub in node.get("properties", {}).items():
        yield prefix + key, sub
        yield from properties(sub, f"{prefix}{key}.")
        if "items" in sub:
            yield from properties(sub["items"], f"{prefix}{key}[].")


def config_keys(value, prefix=""):
    """Dotted keys of a configuration, with [] for the entries of a list."""
    if isinstance(value, dict):
        for key, sub in value.items():
            yield prefix + key
            yield from config_keys(sub, f"{prefix}{key}.")
    elif isinstance(value, list):
        for item in value:
            yield from config_keys(item, prefix[:-1] + "[].")


def test_every_key_has_a_description():
    keys = dict(properties(SCHEMA))
    assert len(keys) > 50
    undescribed = [k for k, sub in keys.items()
                   if not str(sub.get("description", "")).strip()]
    assert not undescribed, f"keys of config/schema.yaml without a description: {undescribed}"


@pytest.mark.parametrize("name", CONFIGS)
def test_every_key_of_the_shipped_configurations_is_in_the_schema(name):
    described = {k for k, _ in properties(SCHEMA)}
    used = set(config_keys(yaml.safe_load((ROOT / "config" / name).read_text())))
    assert used and not used - described, sorted(used - described)


def test_the_walk_sees_nested_and_list_keys():
    keys = {k for k, _ in properties(SCHEMA)}
    assert {"steady.mesh_tol", "chains[].bo", "fig3.bottom.delta",
            "benchmarks.evolve_hard.cases[].t_end"} <= keys
    assert set(config_keys({"a": [{"b": 1}], "c": {"d": 2}})) == {"a", "a[].b", "c", "c.d"}


def test_the_committed_parameter_table_is_what_the_schema_gives():
    from tether.config_table import parameter_table

    configs = {name: yaml.safe_load((ROOT / "config" / name).read_text()) for name in CONFIGS}
    table = "\n".join(parameter_table(SCHEMA, configs)) + "\n"
    assert (ROOT / "config" / "parameters.md").read_text() == table, (
        "rerun: python -m tether.config_table config/schema.yaml config/parameters.md "
        "config/config.yaml config/ci.yaml config/range.yaml")
