"""No function or method of the package (src/), the write-up's builder (paper/) or the
figure scripts (figures/) is longer than MAX_LINES lines, from its ``def`` (decorators
not counted) to its last line, docstring and comments included: a longer one is split
into named pieces."""
import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("src", "paper", "figures")
MAX_LINES = 60


def long_functions(source, limit=MAX_LINES):
    """(qualified name, lines) of the functions in ``source`` longer than ``limit`` lines,
    nested functions and methods included."""
    found = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            name = prefix
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = f"{prefix}{child.name}."
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = child.end_lineno - child.lineno + 1
                if lines > limit:
                    found.append((name[:-1], lines))
            visit(child, name)

    visit(ast.parse(source), "")
    return found


def test_the_counter_sees_long_functions_methods_and_nested_ones():
    def block(lines, indent):
        return "".join(f"{indent}x{i} = {i}\n" for i in range(lines))

    source = ("@decorated\ndef at_the_limit():\n" + block(MAX_LINES - 1, "    ")
              + "class C:\n    def method(self):\n" + block(MAX_LINES, "        ")
              + "def outer():\n    def inner():\n" + block(MAX_LINES, "        ")
              + "    return inner\n")
    assert long_functions(source) == [("C.method", MAX_LINES + 1), ("outer", MAX_LINES + 3),
                                      ("outer.inner", MAX_LINES + 1)]
    assert long_functions(source, limit=MAX_LINES - 1)[0] == ("at_the_limit", MAX_LINES)


@pytest.mark.parametrize("folder", FOLDERS)
def test_no_function_is_longer_than_the_limit(folder):
    files = sorted((ROOT / folder).rglob("*.py"))
    assert files, f"no Python file under {folder}/"
    too_long = [f"{path.relative_to(ROOT)}: {name} ({lines} lines)"
                for path in files for name, lines in long_functions(path.read_text())]
    assert not too_long, (f"functions over {MAX_LINES} lines (split them into named "
                          "pieces):\n" + "\n".join(too_long))
