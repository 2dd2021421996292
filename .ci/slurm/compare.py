"""Compare the science outputs of two runs of the workflow (e.g. local and SLURM).

    python .ci/slurm/compare.py RESULTS_A RESULTS_B

RESULTS_A and RESULTS_B are the run directories of the two runs (data/<run>/: the folder
holding fit/lambda.json and tables/stationary.csv).  Both files must be byte-identical (the
table holds no timings: those are in runtime/).  Prints what differs and exits 1 on a
difference, 2 on a missing file.
"""
import csv
import json
import sys
from pathlib import Path

FIT = Path("fit") / "lambda.json"
TABLE = Path("tables") / "stationary.csv"


def _read_table(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def compare_fit(a, b):
    """Differences between two fit JSON files, as lines (empty: byte-identical)."""
    raw_a, raw_b = a.read_bytes(), b.read_bytes()
    if raw_a == raw_b:
        return []
    out = [f"{FIT}: files differ ({len(raw_a)} and {len(raw_b)} bytes)"]
    ja, jb = json.loads(raw_a), json.loads(raw_b)

    def walk(x, y, key):
        if isinstance(x, dict) and isinstance(y, dict):
            for k in sorted(set(x) | set(y)):
                walk(x.get(k), y.get(k), f"{key}.{k}" if key else k)
        elif x != y:
            out.append(f"  {key}: {x!r} != {y!r}")

    walk(ja, jb, "")
    return out


def compare_table(a, b):
    """Differences between two stationary tables, as lines (empty: byte-identical)."""
    if a.read_bytes() == b.read_bytes():
        return []
    head_a, rows_a = _read_table(a)
    head_b, rows_b = _read_table(b)
    if head_a != head_b:
        return [f"{TABLE}: columns differ: {head_a} != {head_b}"]
    if len(rows_a) != len(rows_b):
        return [f"{TABLE}: {len(rows_a)} rows != {len(rows_b)} rows"]
    out = [f"{TABLE}: files differ"]
    for n, (ra, rb) in enumerate(zip(rows_a, rows_b), start=2):
        for i, name in enumerate(head_a):
            if ra[i] != rb[i]:
                out.append(f"{TABLE} line {n}, {name}: {ra[i]} != {rb[i]}")
    return out


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    a, b = Path(argv[1]), Path(argv[2])
    missing = [str(p) for d in (a, b) for p in (d / FIT, d / TABLE) if not p.is_file()]
    if missing:
        print("compare.py: missing " + ", ".join(missing), file=sys.stderr)
        return 2
    diffs = compare_fit(a / FIT, b / FIT) + compare_table(a / TABLE, b / TABLE)
    if diffs:
        print("\n".join(diffs))
        return 1
    _, rows = _read_table(a / TABLE)
    print(f"same results: {FIT} and {TABLE} ({len(rows)} states) byte-identical")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
