"""The command line: output format and clear errors."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

from tether.cli.main import main
from tether.bie.exact import spheroid_drag


def test_drag_json(capsys):
    assert main(["drag", "--axial", "10", "--equatorial", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("drag", "panels", "seconds", "exact", "rel_error", "unknowns"):
        assert key in out
    assert abs(out["drag"] - spheroid_drag(10, 1)) < 1e-10 * out["drag"]
    assert out["panels"] >= 8 and out["seconds"] > 0


def test_drag_text_and_oblate(capsys):
    assert main(["drag", "--axial", "0.5", "--equatorial", "1", "--panels", "6"]) == 0
    assert "relative error" in capsys.readouterr().out


def test_bad_input_names_the_parameter():
    for args, word in ((["--axial", "-1", "--equatorial", "1"], "--axial"),
                       (["--axial", "nan", "--equatorial", "1"], "--axial"),
                       (["--axial", "1", "--equatorial", "0"], "--equatorial"),
                       (["--axial", "1", "--equatorial", "1", "--panels", "1"], "--panels")):
        proc = subprocess.run([sys.executable, "-m", "tether.cli", "drag", *args],
                              capture_output=True, text=True)
        assert proc.returncode == 2
        assert word in proc.stderr and "Traceback" not in proc.stderr


def test_console_script_installed():
    # the entry point is installed next to the interpreter (pip install -e .)
    exe = shutil.which("tether") or str(Path(sys.executable).parent / "tether")
    proc = subprocess.run([exe, "--version"], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stdout.startswith("tether ")
