"""Measure the CPU time of the README's commands and rewrite its table from the measurement.

    python doc/scripts/timings.py [--repeat N] [--note TEXT]     # measure, write, rewrite
    python doc/scripts/timings.py --render-only                  # rewrite from the results

Each command of :data:`COMMANDS` runs ``--repeat`` times (default 2) as ``python -m
skidsteer ...`` in a fresh temporary folder, with ``NUMBA_NUM_THREADS=1`` and the package
from this checkout's ``src/``; its CPU time is the child's user + system time
(``os.wait4``), so other load on the machine inflates the wall time but hardly the CPU time.
The smallest of the repeats is kept (the first run may fill numba's cache). The results go
to ``doc/scripts/timings.json`` (every sample, the machine, the load average before and after,
the note); the README's table between the markers ``<!-- timings:start -->`` and
``<!-- timings:end -->`` is then rewritten from that file, and
``tests/test_readme_timings.py`` checks that the two agree.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "doc" / "scripts" / "timings.json"
README = ROOT / "README.md"
START, END = "<!-- timings:start -->", "<!-- timings:end -->"

#: (key, README label, arguments of ``skidsteer``), in the README's order. Rows with the
#: same label are printed as one row, their times joined with " / ".
COMMANDS = [
    ("robot_show", "`robot show`", ["robot", "show", "utar"]),
    ("equivalent", "`equivalent`", ["equivalent"]),
    ("map", "`map` (11 x 11, solved)", ["map"]),
    ("simulate", "`simulate` (5 s, dynamic model)", ["simulate", "--v1", "0.2", "--v2", "0.4"]),
    ("deadreckon", "`deadreckon` (60 s)", ["deadreckon"]),
    ("verify", "`verify` (both experiments and their figures)", ["verify", "--out", "v"]),
    ("map_simulate", "`map --method simulate` (11 x 11, each point from rest)",
     ["map", "--method", "simulate"]),
    ("track_circle", "`track --path circle` / `square` / `figure8`",
     ["track", "--path", "circle"]),
    ("track_square", "`track --path circle` / `square` / `figure8`",
     ["track", "--path", "square"]),
    ("track_figure8", "`track --path circle` / `square` / `figure8`",
     ["track", "--path", "figure8"]),
    ("report", "`report` (grid 101)", ["report", "--out", "r", "--quiet"]),
    ("calibrate", "`calibrate warthog_asphalt` (all models, shipped data)",
     ["calibrate", "warthog_asphalt"]),
]


def cpu_seconds(argv: list[str], cwd: Path) -> float:
    """User + system CPU time (s) of ``python -m skidsteer ARGV`` run to completion."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1", MPLBACKEND="Agg",
               PYTHONPATH=str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-m", "skidsteer", *argv], cwd=cwd, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    err = proc.stderr.read().decode(errors="replace")
    proc.stderr.close()
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        raise SystemExit(f"skidsteer {' '.join(argv)} exited {code}: {err.strip()[-300:]}")
    return usage.ru_utime + usage.ru_stime


def measure(repeat: int, note: str) -> dict:
    load_before = os.getloadavg()
    rows = []
    for key, label, argv in COMMANDS:
        samples = []
        for _ in range(repeat):
            with tempfile.TemporaryDirectory() as d:
                samples.append(cpu_seconds(argv, Path(d)))
        rows.append({"key": key, "label": label, "argv": argv, "cpu_s": samples,
                     "cpu_min_s": min(samples)})
        print(f"{key:15s} {min(samples):7.2f} s  ({', '.join(f'{s:.2f}' for s in samples)})",
              file=sys.stderr)
    return {"what": "CPU seconds (user + system) of python -m skidsteer ARGS, the smallest "
                    f"of {repeat} runs, NUMBA_NUM_THREADS=1",
            "machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                        "python": platform.python_version()},
            "date": time.strftime("%Y-%m-%d", time.gmtime()),
            "load_average_before": list(load_before), "load_average_after":
                list(os.getloadavg()), "note": note, "commands": rows}


def _fmt(s: float) -> str:
    """A CPU time as printed: two significant digits (0.23 s, 1.7 s, 14 s)."""
    if s < 1:
        return f"{s:.2f}"
    return f"{s:.1f}" if s < 10 else f"{s:.0f}"


def render(results: dict) -> str:
    """The README's table (with its markers) from a results dict."""
    order, times = [], {}
    for row in results["commands"]:
        if row["label"] not in times:
            order.append(row["label"])
            times[row["label"]] = []
        times[row["label"]].append(_fmt(row["cpu_min_s"]))
    lines = [START, "| command | CPU time |", "|---|---|"]
    lines += [f"| {label} | {' / '.join(times[label])} s |" for label in order]
    load = results.get("load_average_before") or [0.0]
    m = results.get("machine", {})
    lines.append("")
    lines.append(f"Measured {results.get('date', '')} by `doc/scripts/timings.py` on "
                 f"{m.get('cpus', '?')} cores (load average {load[0]:.1f} before the run"
                 + (f"; {results['note']}" if results.get("note") else "") + ").")
    lines.append(END)
    return "\n".join(lines)


def rewrite_readme(results: dict, readme: Path = README) -> None:
    text = readme.read_text(encoding="utf-8")
    a, b = text.index(START), text.index(END) + len(END)
    readme.write_text(text[:a] + render(results) + text[b:], encoding="utf-8")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--note", default="", help="Printed under the table, e.g. 'under load'.")
    ap.add_argument("--render-only", action="store_true",
                    help="Rewrite the README from the results file; measure nothing.")
    args = ap.parse_args(argv)
    if args.render_only:
        results = json.loads(RESULTS.read_text())
    else:
        results = measure(max(1, args.repeat), args.note)
        RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    rewrite_readme(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
