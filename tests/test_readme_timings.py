"""The README's CPU-time table is generated from a measurement (issue 25, item 9): it is
exactly what doc/scripts/timings.py renders from doc/scripts/timings.json, and that file
covers every command the script measures. Nothing is timed here."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location("timings", ROOT / "doc" / "scripts" /
                                                  "timings.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_readme_table_is_the_rendered_results():
    t = _script()
    results = json.loads(t.RESULTS.read_text())
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    a, b = readme.index(t.START), readme.index(t.END) + len(t.END)
    assert readme[a:b] == t.render(results)


def test_results_cover_every_command():
    t = _script()
    results = json.loads(t.RESULTS.read_text())
    keys = [r["key"] for r in results["commands"]]
    assert keys == [k for k, _, _ in t.COMMANDS]
    for r in results["commands"]:
        assert r["cpu_s"] and r["cpu_min_s"] == min(r["cpu_s"]) > 0
        assert r["argv"] == next(argv for k, _, argv in t.COMMANDS if k == r["key"])


def test_render_rewrites_between_markers(tmp_path):
    t = _script()
    fake = {"date": "2000-01-01", "machine": {"cpus": 2}, "load_average_before": [0.5],
            "note": "", "commands": [{"key": k, "label": lab, "argv": a, "cpu_s": [1.234],
                                      "cpu_min_s": 1.234} for k, lab, a in t.COMMANDS]}
    readme = tmp_path / "README.md"
    readme.write_text(f"before\n{t.START}\nold\n{t.END}\nafter\n")
    t.rewrite_readme(fake, readme)
    text = readme.read_text()
    assert text.startswith("before\n") and text.endswith("\nafter\n") and "old" not in text
    assert "| `calibrate warthog_asphalt` (all models, shipped data) | 1.2 s |" in text
    assert "| `track --path circle` / `square` / `figure8` | 1.2 / 1.2 / 1.2 s |" in text
