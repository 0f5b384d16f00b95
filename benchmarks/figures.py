"""Write the benchmark figures into the README and doc/performance.md from a results file,
so that the numbers there cannot go stale.

Usage::

    python benchmarks/run.py --json > benchmarks/results/current.json
    python benchmarks/figures.py                 # rewrite the marked sections
    python benchmarks/figures.py --check         # exit 1 if a section differs (a test runs this)

A marked section is the text between the lines ``<!-- figures:NAME -->`` and
``<!-- /figures:NAME -->``; NAME is a key of :data:`SECTIONS`. Only those lines change.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: The results file the documents quote.
RESULTS = ROOT / "benchmarks" / "results" / "current.json"
#: Documents with marked sections.
DOCUMENTS = (ROOT / "README.md", ROOT / "doc" / "performance.md")


def _t(seconds: float) -> str:
    """A time with its unit (s, ms, us)."""
    if seconds >= 1.0:
        return f"{seconds:.3g} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.3g} ms"
    return f"{seconds * 1e6:.3g} us"


def _x(ratio: float) -> str:
    return f"{ratio:.3g}x" if ratio < 100 else f"{ratio:.0f}x"


def _row(res: dict, key: str) -> str:
    r = res[key]
    return f"{_t(r['median'])} (CPU {_t(r['cpu_median'])})"


def _load(res: dict) -> str:
    a, b = res.get("load_average_start", []), res.get("load_average_end", [])
    return f"load average {a[0] if a else '?'} at the start, {b[0] if b else '?'} at the end"


def summary(res: dict) -> str:
    """The README's short table: the headline figures and their baselines."""
    m = res["machine"]
    lines = [f"Measured by `python benchmarks/run.py{' --quick' if res.get('quick') else ''}` "
             f"({m.get('cores', '?')} cores, {_load(res)}; medians of at least 5 repeats, "
             "ratios measured in one process):", "",
             "| figure | skidsteer | baseline | ratio |", "|---|---|---|---|"]
    if "paper_grid" in res:
        lines.append(f"| paper grid 11 x 11 with stability | {_row(res, 'paper_grid')} | "
                     f"scipy `root` per point {_row(res, 'paper_grid_root')} | "
                     f"{_x(res['paper_grid_speedup_root'])} |")
    if "map_1e6" in res:
        lines.append(f"| map of 10^6 points with stability | {_row(res, 'map_1e6')} | "
                     f"numpy backend {_t(res['map_1e6_numpy_seconds_per_point'] * 1e6)} "
                     f"(extrapolated) | {_x(res['map_1e6_speedup_numpy'])} |")
    if "batch_sim" in res:
        lines.append(f"| batch {res['batch_sim_robots']} robots x 10 s "
                     f"({res['batch_sim_integrator']}) | {_row(res, 'batch_sim')} | LSODA one "
                     f"by one, per robot x{res['batch_sim_robots']} | "
                     f"{_x(res['batch_sim_speedup_lsoda'])} |")
    if "qk_vector" in res:
        lines.append(f"| 10^6 map queries | {_row(res, 'qk_vector')} | "
                     f"`RegularGridInterpolator` {_row(res, 'qk_vector_grid_interpolator')} | "
                     f"{_x(res['qk_speedup_grid_interpolator'])} |")
        lines.append(f"| one map query | {_row(res, 'qk_scalar')} | plain-Python bilinear "
                     f"{_row(res, 'qk_scalar_plain_python')} | "
                     f"{res['qk_scalar_over_plain_python']:.2f} |")
    if "busy_over_idle_max" in res:
        worst = max((k for k in res if k.startswith("busy_over_idle_") and k != "busy_over_idle_max"),
                    key=lambda k: res[k])
        name = worst[len("busy_over_idle_"):]
        lines.append(f"| beside one busy process, slowest command ({name.replace('_', ' ')}) "
                     f"| {_t(res[f'contention_{name}_idle_seconds'] * res[worst])} | the same "
                     f"idle {_t(res[f'contention_{name}_idle_seconds'])} | "
                     f"{res[worst]:.2f} |")
    return "\n".join(lines)


def goals(res: dict) -> str:
    """doc/performance.md's table: every goal of run.py's GOALS with its value."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from run import GOALS, FLOORS

    lines = [f"`benchmarks/results/{RESULTS.name}`: {_load(res)}; "
             f"{res['machine'].get('cpu', '?')}, numba {res['machine'].get('numba')} with "
             f"{res['machine'].get('numba_threads')} threads.", "",
             "| figure | value | unit | goal | CI floor |", "|---|---|---|---|---|"]
    for key, (goal, test, unit) in GOALS.items():
        if key not in res:
            continue
        v = res[key]
        text = f"{v:.3g}" if isinstance(v, float) else str(v)
        verdict = "" if test is None else (" (met)" if test(v) else " (not met)")
        floor = FLOORS.get(key)
        lines.append(f"| {key} | {text} | {unit} | {goal}{verdict} | "
                     f"{'' if floor is None else floor[0]} |")
    return "\n".join(lines)


#: Section name -> renderer of the results.
SECTIONS = {"summary": summary, "goals": goals}


def rewrite(text: str, res: dict) -> str:
    """``text`` with every marked section replaced by its rendering of ``res``."""
    out = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        out.append(line)
        name = line.strip()[len("<!-- figures:"):-len(" -->")] \
            if line.strip().startswith("<!-- figures:") else None
        if name in SECTIONS:
            end = f"<!-- /figures:{name} -->"
            j = i + 1
            while j < len(lines) and lines[j].strip() != end:
                j += 1
            if j == len(lines):
                raise SystemExit(f"figures: section {name} has no end marker {end}")
            out.append(SECTIONS[name](res))
            out.append(lines[j])
            i = j
        i += 1
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", type=Path, default=RESULTS)
    ap.add_argument("--check", action="store_true",
                    help="only compare; exit 1 if a document differs from the results")
    args = ap.parse_args(argv)
    res = json.loads(args.results.read_text())
    sys.path.insert(0, str(ROOT / "src"))
    from skidsteer.base.io import atomic_write

    stale = []
    for doc in DOCUMENTS:
        old = doc.read_text()
        new = rewrite(old, res)
        if new != old:
            stale.append(doc.name)
            if not args.check:
                atomic_write(doc, new)
    if args.check and stale:
        print("figures: out of date with the results file: " + ", ".join(stale)
              + " (run python benchmarks/figures.py)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
