"""Compare two runs' JSON results number by number: what moved, and by how much.

Run: .venv/bin/python bench/compare_results.py OLD NEW [--ignore KEY ...] [--top N]

OLD and NEW are JSON files or folders of them (matched by relative path).  Every number at the same place
in both is compared; times, paths and other fields that differ between any two runs (--ignore, with a
default list) are left out.  Prints, per file, the count of numbers compared, how many differ and the
largest absolute difference with where it is; a key or list entry present in one run only is reported too.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

RUN_FIELDS = ("time", "_s", "wall", "latency", "stamp", "bag", "logs", "domain_id", "path", "key", "date",
              "from_cache", "compute_time", "exit_codes", "jobs", "build", "decision_time", "first_time", "last_time",
              "rate_hz", "p50", "p99", "max_ms", "iterations", "starts", "start")


def _ignored(key: str, ignore: tuple) -> bool:
    return any(part in key for part in ignore)


def walk(old, new, where: str, ignore: tuple, out: dict) -> None:
    if isinstance(old, dict) and isinstance(new, dict):
        for key in sorted(set(old) | set(new)):
            if _ignored(str(key), ignore):
                continue
            if key not in old or key not in new:
                out["structure"].append(f"{where}/{key}: only in {'new' if key in new else 'old'}")
                continue
            walk(old[key], new[key], f"{where}/{key}", ignore, out)
    elif isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            out["structure"].append(f"{where}: {len(old)} entries -> {len(new)}")
        for i, (a, b) in enumerate(zip(old, new)):
            walk(a, b, f"{where}[{i}]", ignore, out)
    elif isinstance(old, bool) or isinstance(new, bool) or not (isinstance(old, (int, float))
                                                                 and isinstance(new, (int, float))):
        if old != new:
            out["structure"].append(f"{where}: {old!r} -> {new!r}")
    else:
        out["numbers"] += 1
        if math.isnan(old) and math.isnan(new):
            return
        difference = abs(new - old)
        if difference > 0:
            out["differ"] += 1
            if difference > out["largest"][0]:
                out["largest"] = (difference, where, old, new)


def compare(old_path: Path, new_path: Path, ignore: tuple) -> dict:
    out = {"numbers": 0, "differ": 0, "largest": (0.0, "", None, None), "structure": []}
    walk(json.loads(old_path.read_text()), json.loads(new_path.read_text()), "", ignore, out)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--ignore", nargs="*", default=list(RUN_FIELDS),
                        help="leave out keys containing any of these (default: times, paths, counts of work)")
    parser.add_argument("--top", type=int, default=10, help="structural differences shown per file")
    args = parser.parse_args()
    old, new = Path(args.old), Path(args.new)
    pairs = ([(old, new)] if old.is_file() else
             [(path, new / path.relative_to(old)) for path in sorted(old.rglob("*.json"))])
    worst, exit_code = 0.0, 0
    for old_file, new_file in pairs:
        if not new_file.exists():
            print(f"{old_file}: no {new_file}")
            exit_code = 1
            continue
        result = compare(old_file, new_file, tuple(args.ignore))
        difference, where, a, b = result["largest"]
        worst = max(worst, difference)
        print(f"{new_file}: {result['numbers']} numbers, {result['differ']} differ"
              + (f", largest {difference:.3g} at {where} ({a!r} -> {b!r})" if result["differ"] else ""))
        for line in result["structure"][:args.top]:
            print(f"    {line}")
        if result["structure"]:
            exit_code = 1
    print(f"largest difference over every file: {worst:.3g}")
    return exit_code


if __name__ == "__main__":
    sys.exit(main())
