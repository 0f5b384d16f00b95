"""Regenerate mypy's baseline in pyproject.toml: the error codes still found per module.

The baseline is the tail of ``pyproject.toml`` after the line that starts with
``# The baseline:``; each module there has its remaining error codes disabled so that CI is
clean while every other check runs. Run after a change that adds or fixes type errors::

    python tools/mypy_baseline.py          # rewrite the baseline from a fresh mypy run
    python tools/mypy_baseline.py --check  # exit 1 if the baseline would change

It removes the old baseline, runs ``mypy`` (configured in pyproject.toml), and writes one
override per module with the codes it reported, sorted. A module that becomes clean drops
out, so the list only shrinks as modules are fixed.
"""

from __future__ import annotations

import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = ROOT / "pyproject.toml"
MARK = "# The baseline:"
HEADER = """# The baseline: error codes still found per module when typing was switched on (issue 24),
# disabled there so CI is clean; remove a code once its module is fixed. Everything
# else in these modules is checked. Regenerate: python tools/mypy_baseline.py
"""
ERROR = re.compile(r"^(src/[^:]+\.py):\d+: error: .*\[([a-z0-9-]+)\]$")


def _module(path: str) -> str:
    mod = path[len("src/"):-len(".py")].replace("/", ".")
    return mod[: -len(".__init__")] if mod.endswith(".__init__") else mod


def baseline_text(mypy_output: str) -> str:
    codes: dict[str, set[str]] = defaultdict(set)
    for line in mypy_output.splitlines():
        m = ERROR.match(line.strip())
        if m:
            codes[_module(m.group(1))].add(m.group(2))
    blocks = [HEADER]
    for mod in sorted(codes):
        listed = ", ".join(f'"{c}"' for c in sorted(codes[mod]))
        blocks.append(f'[[tool.mypy.overrides]]\nmodule = "{mod}"\n'
                      f"disable_error_code = [{listed}]\n")
    return "\n".join(blocks)


def main(argv: list[str]) -> int:
    text = PYPROJECT.read_text()
    head, sep, _ = text.partition(MARK)
    if not sep:
        print(f"pyproject.toml has no line starting with {MARK!r}", file=sys.stderr)
        return 2
    tmp = PYPROJECT.with_suffix(".toml.mypy-baseline")
    PYPROJECT.rename(tmp)
    try:
        PYPROJECT.write_text(head)                   # no baseline: every error shows
        run = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True,
                             text=True)
    finally:
        PYPROJECT.unlink(missing_ok=True)
        tmp.rename(PYPROJECT)
    new = head + baseline_text(run.stdout)
    if "--check" in argv:
        return 0 if new == text else 1
    PYPROJECT.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
