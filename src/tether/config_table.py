"""The workflow's parameters as a table: every key of config/schema.yaml with its
description, its accepted values and its value in the shipped configurations.

Usage: python -m tether.config_table SCHEMA.yaml OUT.md CONFIG.yaml [CONFIG.yaml ...]

The table is generated, so that the configuration's documentation (config/README.md
includes OUT.md) says what the schema says; tests/test_config_schema.py checks that the
committed table is what this writes.
"""
import argparse
import json
from pathlib import Path

import yaml

from .analysis.markdown import markdown_table
from .atomic import atomic_output

#: a configuration value longer than this is shown by its length
WIDE = 40


def schema_keys(node, prefix=""):
    """(dotted key, schema) of every property under ``node``, lists' items as ``key[].``."""
    for key, sub in node.get("properties", {}).items():
        yield prefix + key, sub
        yield from schema_keys(sub, f"{prefix}{key}.")
        if "items" in sub:
            yield from schema_keys(sub["items"], f"{prefix}{key}[].")


def accepted(sub, definitions):
    """The accepted values of a schema node, in a few words."""
    if "$ref" in sub:
        sub = {**definitions[sub["$ref"].split("/")[-1]], **sub}
    if "enum" in sub:
        return "one of " + ", ".join(str(v) for v in sub["enum"])
    kind = sub.get("type", "")
    kind = " or ".join(kind) if isinstance(kind, list) else kind
    bounds = []
    for key, sign in (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="),
                      ("exclusiveMaximum", "<")):
        if key in sub:
            bounds.append(f"{sign} {sub[key]:g}")
    return " ".join([kind] + [", ".join(bounds)] if bounds else [kind]).strip()


def value_of(config, key):
    """The value of a dotted key in a configuration (None where it is not set or the key
    is inside a list)."""
    if "[]" in key:
        return None
    node = config
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def shown(value):
    if value is None or isinstance(value, dict):
        return ""
    text = json.dumps(value)
    if len(text) > WIDE:
        return f"{len(value)} entries" if isinstance(value, list) else text[:WIDE] + "..."
    return f"`{text}`"


def parameter_table(schema, configs):
    """The lines of the table: key, accepted values, one column per named configuration
    ({name: config}), description."""
    definitions = schema.get("definitions", {})
    rows = [[f"`{key}`", accepted(sub, definitions),
             *(shown(value_of(config, key)) for config in configs.values()),
             " ".join(str(sub.get("description", "")).split())]
            for key, sub in schema_keys(schema)]
    return markdown_table(["key", "accepted", *configs, "description"], rows)


def main(argv=None):
    p = argparse.ArgumentParser(description="The workflow's parameters as a Markdown table.")
    p.add_argument("schema")
    p.add_argument("out")
    p.add_argument("configs", nargs="+")
    a = p.parse_args(argv)
    schema = yaml.safe_load(Path(a.schema).read_text())
    configs = {Path(c).name: yaml.safe_load(Path(c).read_text()) for c in a.configs}
    with atomic_output(a.out) as tmp:
        Path(tmp).write_text("\n".join(parameter_table(schema, configs)) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
