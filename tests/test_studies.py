"""The studies are drivers of tested package code: every function or class a script in
studies/ takes from ``tether`` (imported by name, or an attribute of an imported
``tether`` module) is referred to by some test file (imported, called or named), so that
no study rests on code that no test exercises; and the stall study's driver refuses a
case it cannot measure."""
import ast
import importlib
import inspect
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _tether_modules(tree):
    """{local name: module} of the ``tether`` modules a file binds, and [(local name,
    object, where)] of the other objects it imports from ``tether``."""
    modules, objects = {}, []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "tether":
                    module = importlib.import_module(alias.name)
                    if alias.asname:
                        modules[alias.asname] = module
                    else:
                        modules["tether"] = importlib.import_module("tether")
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module \
                and node.module.split(".")[0] == "tether":
            parent = importlib.import_module(node.module)
            for alias in node.names:
                name = alias.asname or alias.name
                obj = getattr(parent, alias.name, None)
                if obj is None:                  # a submodule not imported by its package
                    obj = importlib.import_module(f"{node.module}.{alias.name}")
                if inspect.ismodule(obj):
                    modules[name] = obj
                else:
                    objects.append((name, obj, f"{node.module}.{alias.name}"))
    return modules, objects


def _attribute_objects(tree, modules):
    """[(object, dotted name)] of the attributes a file reads from its ``tether`` modules
    (``se.rhs``, ``tether.steady.solve.solve_state``)."""
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Attribute):
            continue
        chain, value = [node.attr], node.value
        while isinstance(value, ast.Attribute):
            chain.append(value.attr)
            value = value.value
        if not (isinstance(value, ast.Name) and value.id in modules):
            continue
        obj, names = modules[value.id], [modules[value.id].__name__]
        for attr in reversed(chain):        # down to the first attribute not a module
            obj = getattr(obj, attr, None)
            names.append(attr)
            if not inspect.ismodule(obj):
                break
        if obj is not None and not inspect.ismodule(obj):
            found.append((obj, ".".join(names)))
    return found


def _is_code(obj):
    """A function or a class (not a constant, a table or a module)."""
    return callable(obj) and not inspect.ismodule(obj)


def used_by(path):
    """{id(object): dotted name} of the ``tether`` functions and classes a file uses."""
    tree = ast.parse(Path(path).read_text())
    modules, objects = _tether_modules(tree)
    used = {id(obj): where for _, obj, where in objects if _is_code(obj)}
    used.update({id(obj): where for obj, where in _attribute_objects(tree, modules)
                 if _is_code(obj)})
    return used


def test_every_tether_function_a_study_uses_is_exercised_by_a_test():
    tested = set()
    for path in sorted((ROOT / "tests").glob("test_*.py")):
        tested |= set(used_by(path))
    studies = sorted((ROOT / "studies").glob("*.py"))
    assert studies
    missing = [f"{path.name}: {where}" for path in studies
               for key, where in sorted(used_by(path).items(), key=lambda kv: kv[1])
               if key not in tested]
    assert not missing, "used by a study, referred to by no test:\n" + "\n".join(missing)


def test_the_scan_sees_imports_and_module_attributes(tmp_path):
    # what the check above relies on: a name imported from a tether module, an attribute
    # of an imported tether module (through a chain), and no constant or module
    script = tmp_path / "study.py"
    script.write_text("from tether import code_version, threads\n"
                      "from tether.steady import shape_equation as se\n"
                      "import tether.steady.solve\n"
                      "from tether.bie.rigid import NEAR_NULL\n"
                      "threads.limit(1)\n"
                      "se.rhs(1, 2)\n"
                      "tether.steady.solve.solve_state(0.9, 1.0)\n"
                      "x = se.N_COMP\n")
    from tether import code_version, threads
    from tether.steady import shape_equation, solve

    used = used_by(script)
    assert set(used) == {id(code_version), id(threads.limit), id(shape_equation.rhs),
                         id(solve.solve_state)}
    assert used[id(shape_equation.rhs)] == "tether.steady.shape_equation.rhs"


def _stall_study(tmp_path, *args):
    return subprocess.run(
        [sys.executable, str(ROOT / "studies" / "stall_diagnosis.py"), "--states",
         str(tmp_path / "a.h5"), str(tmp_path / "b.h5"), "--mesh-tols", "1e-10",
         "--max-panels", "600", *args, "--out", str(tmp_path / "stall.json"), "--md",
         str(tmp_path / "stall.md")], capture_output=True, text=True)


def test_the_stall_study_refuses_bad_cases(tmp_path):
    # a case the study cannot measure is refused before any work: exit status 2, the
    # option named, nothing written
    for args, option in ((["--crossing", "800", "850", "--probe", "800"], "--probe"),
                         (["--crossing", "850", "800", "--probe", "800"], "--crossing"),
                         (["--crossing", "800", "850", "--probe", "850", "--max-panels",
                           "0"], "--max-panels"),
                         (["--crossing", "800", "850", "--probe", "850"], "a.h5")):
        run = _stall_study(tmp_path, *args)
        assert run.returncode == 2 and option in run.stderr
    assert not list(tmp_path.iterdir())
