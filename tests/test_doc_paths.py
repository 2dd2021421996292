"""Every repository path and every ``tether.*`` name quoted in the documentation and in
the code's docstrings and comments exists.

Quoted paths: anything that starts with a top-level folder of the repository
(``src/...``, ``docs/...``, ``data/full/...``, ...) in README.md, BENCHMARKS.md, docs/,
config/ and paper/README.md, and in the docstring of every Python module; and the targets
of relative Markdown links.  A path exists if it is in the checkout, or, for an output of
the workflow (``data/<run>/...``, or the same path relative to a run directory as in
"``figures/*.png`` of the run"), if a rule of rules/*.smk writes it.  Placeholders
(``<run>``, ``d<Delta>``, ``*``, ``{json,md}``) match any name.  A dotted name
``tether.a.b`` in the pages or anywhere in a tracked Python file must be a module or an
attribute of one.
"""
import ast
import importlib
import fnmatch
import functools
import itertools
import re
import subprocess
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
TOP = ("src", "data", "docs", "tests", "benchmarks", "figures", "studies", "rules", "config",
       "paper", "envs", "profiles", ".ci")
PATH = re.compile(r"(?<![\w./<>{}*-])((?:%s)/(?:[\w./<>*+-]|\{[\w,]+\})*(?:[\w>*]|\{[\w,]+\}))"
                  % "|".join(re.escape(t) for t in TOP))
LINK = re.compile(r"\]\(([^)\s#]+)(?:#[^)]*)?\)")
# a placeholder: <name>, {name} / {{name}} of a rule, or a glob star
PLACEHOLDER = re.compile(r"<[^<>/]+>|\{\{?[^{}/]*(?:\([^()]*\))?\}?\}|\*+")
OUTPUT_ROOTS = {"OUT": "", "RUNTIME": "runtime/", "LOGS": "logs/"}
NAME = re.compile(r"(?<![\w./-])(tether(?:\.[A-Za-z_]\w*)+)")
OUTPUT = re.compile(r"\{(%s)\}/([^\"']+)" % "|".join(OUTPUT_ROOTS))


def quoted_paths(text):
    """The repository paths quoted in ``text``, braces expanded ({json,md})."""
    out = []
    for m in PATH.finditer(text):
        parts = re.split(r"(\{[\w,]+\})", m.group(1))
        choices = [p[1:-1].split(",") if p.startswith("{") and "," in p else [p]
                   for p in parts]
        out += ["".join(c) for c in itertools.product(*choices)]
    return out


def glob_form(path):
    """``path`` with every placeholder as ``*``."""
    return PLACEHOLDER.sub("*", path)


def workflow_outputs(root=ROOT):
    """Every output of the rules, relative to the run directory, placeholders as ``*``."""
    outs = set()
    for smk in sorted((root / "rules").glob("*.smk")):
        for m in OUTPUT.finditer(smk.read_text()):
            outs.add(glob_form(OUTPUT_ROOTS[m.group(1)] + m.group(2)))
    return outs


def run_names(root=ROOT):
    return {yaml.safe_load(p.read_text()).get("run") for p in (root / "config").glob("*.yaml")
            } - {None}


def is_output(rel, outputs):
    """Whether ``rel`` (relative to a run directory) is an output or a folder of outputs."""
    g = glob_form(rel.rstrip("/"))
    return any(g == o or fnmatch.fnmatch(o, g) or fnmatch.fnmatch(g, o)
               or fnmatch.fnmatch(o, g + "/*") for o in outputs)


def exists(path, outputs, runs, root=ROOT):
    """Whether ``path`` names a file or folder of the checkout or an output of the
    workflow (see the module docstring)."""
    g = glob_form(path.rstrip("/"))
    if "*" in g:
        if any(True for _ in root.glob(g)):
            return True
    elif (root / g).exists():
        return True
    head, _, rest = path.partition("/")
    if head == "data":
        run, _, rest = rest.partition("/")
        if not (run in runs or PLACEHOLDER.fullmatch(run)):
            return False              # data/<not a run>/...: a path from another layout
        if (rest and run in runs and "*" not in g and not ignored(path, root)
                and not is_folder_of_outputs(rest, outputs)):
            return False              # an output git keeps (data/full/figures/...): missing
        return rest == "" or is_output(rest, outputs)
    return is_output(path, outputs)


def is_folder_of_outputs(rel, outputs):
    """Whether ``rel`` is a folder that holds outputs (data/ci/states, runtime)."""
    g = glob_form(rel.rstrip("/"))
    return any(fnmatch.fnmatch(o, g + "/*") for o in outputs)


@functools.lru_cache(maxsize=None)
def ignored(path, root=ROOT):
    """Whether git ignores ``path``: the outputs of a run that are not committed."""
    return subprocess.run(["git", "check-ignore", "-q", path], cwd=root).returncode == 0


def documents(root=ROOT):
    """(name, text) of every text whose quoted paths are checked: the pages without the
    text of their include blocks (generated files, quoted as they are:
    tests/test_docs.py::test_every_included_generated_file_is_quoted_as_it_is)."""
    from tether.analysis.markdown import INCLUDE

    pages = [root / "README.md", root / "BENCHMARKS.md", root / "paper" / "README.md",
             *sorted((root / "docs").glob("*.md")), *sorted((root / "config").glob("*.md"))]
    for page in pages:
        if page.exists():
            yield page, INCLUDE.sub(lambda m: f"<!-- include {m.group(1)} -->",
                                    page.read_text())
    tracked = subprocess.run(["git", "ls-files", "*.py"], cwd=root, capture_output=True,
                             text=True, check=True).stdout.split()
    for name in tracked:
        source = (root / name).read_text()
        yield root / name, ast.get_docstring(ast.parse(source)) or ""


def missing_paths(docs, root=ROOT):
    """['file: path', ...] of the quoted paths that do not exist."""
    outputs, runs = workflow_outputs(root), run_names(root)
    bad = []
    for page, text in docs:
        for path in quoted_paths(text):
            if not exists(path, outputs, runs, root):
                bad.append(f"{page.relative_to(root)}: {path}")
        if page.suffix == ".md":
            for target in LINK.findall(text):
                if "://" in target or target.startswith("mailto:"):
                    continue
                if not (page.parent / target).resolve().exists():
                    bad.append(f"{page.relative_to(root)}: link {target}")
    return bad


def resolves(name):
    """Whether ``name`` (a.b.c) is an importable module or an attribute of one."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


def missing_names(texts):
    """['file: name', ...] of the tether.* names in ``texts`` that do not resolve."""
    bad = []
    for page, text in texts:
        for name in dict.fromkeys(m.group(1) for m in NAME.finditer(text)):
            if not name.endswith((".py", ".h5", ".md")) and not resolves(name):
                bad.append(f"{page.relative_to(ROOT)}: {name}")
    return bad


def test_every_quoted_path_exists():
    bad = missing_paths(documents())
    assert not bad, "quoted paths that do not exist:\n" + "\n".join(bad)


def test_the_documents_quote_paths():
    # the scan itself works: the pages quote paths of every kind it checks
    found = [p for _, text in documents() for p in quoted_paths(text)]
    assert len(found) > 200
    assert any(p.startswith("data/<run>/") for p in found)
    assert any(p.startswith("src/tether/") for p in found)


def test_every_tether_name_resolves():
    pages = [(page, text) for page, text in documents() if page.suffix == ".md"]
    tracked = subprocess.run(["git", "ls-files", "*.py"], cwd=ROOT, capture_output=True,
                             text=True, check=True).stdout.split()
    # this file plants wrong names on purpose (test_a_wrong_name_is_reported)
    sources = [(ROOT / name, (ROOT / name).read_text()) for name in tracked
               if ROOT / name != Path(__file__).resolve()]
    bad = missing_names(pages + sources)
    assert not bad, "tether.* names that do not exist:\n" + "\n".join(bad)


def test_a_wrong_name_is_reported():
    page = ROOT / "README.md"
    assert missing_names([(page, "(:mod:`tether.evolve_spectral`)")])
    assert missing_names([(page, "tether.analysis.fit.NO_SUCH_NAME")])
    assert missing_names([(page, "`tether.analysis.fit.LENGTHS`, tether.cli.main.")]) == []


@pytest.mark.parametrize("text", [
    "see `docs/no_such_page.md`",
    "Usage: python benchmarks/reach.py --out data/reach/d0.93.csv",     # before run dirs
    "written to data/full/benchmarks/no_such_study.json",
    "data/full/figures/fig2_shape.pdf (one letter off: the committed figure is missing)",
    "the state data/<run>/states/d<Delta>/bo<Bo>.hdf5",
    "a link [here](docs/missing.md)",
    "tests/test_ellip.py",
])
def test_a_wrong_path_is_reported(text):
    assert missing_paths([(ROOT / "README.md", text)])


@pytest.mark.parametrize("text", [
    "`src/tether/atomic.py` and docs/lambda.md",
    "data/<run>/states/d<Delta>/bo<Bo>.h5 and data/full/states/d0.97/bo490.h5",
    "data/ci/logs/steady/d1.05_bo250.log",
    "`figures/*.png` of the run, its `paper/lambda.tex`",
    "data/full/benchmarks/long_time_comparison.{json,md}",
    "[Fig. 2](data/full/figures/fig2_shapes.png)",
])
def test_a_right_path_is_accepted(text):
    assert missing_paths([(ROOT / "README.md", text)]) == []


def test_braces_and_placeholders():
    assert quoted_paths("x data/full/a.{json,md}.") == ["data/full/a.json", "data/full/a.md"]
    assert glob_form("states/d{{delta}}/bo{state_name(d, b)}.h5") == "states/d*/bo*.h5"
    assert glob_form("data/<run>/logs/d<Delta>_bo<Bo>.log") == "data/*/logs/d*_bo*.log"
