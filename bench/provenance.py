"""Which code a benchmark measured: the commit, for the figures that record it (run_all.py,
envelope_verification.py)."""

import subprocess
from pathlib import Path


def commit_of_the_tree() -> str:
    """HEAD, with "+changes" when the code in the working tree (the package, the benchmarks) differs from it: the
    figures are of the tree, not of HEAD."""
    here = Path(__file__).parent
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=here)
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ":(top)tiltrotor_advisor",
                            ":(top)bench/*.py"], capture_output=True, text=True, cwd=here).stdout.strip()
    return (head.stdout.strip() or "unknown") + ("+changes" if dirty else "")
