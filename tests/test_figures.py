"""The benchmark figures quoted in README.md and doc/performance.md are those of the
results file (benchmarks/results/current.json), rendered by benchmarks/figures.py: a
figure cannot go stale without this test failing. Nothing is timed here."""

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _figures():
    spec = importlib.util.spec_from_file_location("figures", ROOT / "benchmarks" / "figures.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_documents_quote_the_results_file():
    fig = _figures()
    res = json.loads(fig.RESULTS.read_text())
    for doc in fig.DOCUMENTS:
        text = doc.read_text()
        assert "<!-- figures:" in text, doc            # each document has a marked section
        assert fig.rewrite(text, res) == text, (
            f"{doc.name} is out of date with {fig.RESULTS.name}: run "
            "python benchmarks/figures.py")


def test_rewrite_replaces_only_the_marked_section():
    # a made-up results file (one figure) and a text with one marked section
    fig = _figures()
    res = json.loads(fig.RESULTS.read_text())
    text = "before\n<!-- figures:summary -->\nold numbers\n<!-- /figures:summary -->\nafter"
    out = fig.rewrite(text, res)
    assert out.startswith("before\n<!-- figures:summary -->\n")
    assert out.endswith("\n<!-- /figures:summary -->\nafter")
    assert "old numbers" not in out and fig.summary(res) in out
    assert fig.rewrite(out, res) == out                  # idempotent


def test_summary_quotes_the_contention_figure_when_measured():
    # a results file with the contention figures (benchmarks/run.py --contention or
    # --gate): the README's summary names the slowest command beside a busy process and
    # its ratio to its idle time
    fig = _figures()
    res = json.loads(fig.RESULTS.read_text())
    res.update({"busy_over_idle_map": 1.4, "busy_over_idle_cli_map": 1.8,
                "busy_over_idle_max": 1.8, "contention_map_idle_seconds": 0.2,
                "contention_cli_map_idle_seconds": 1.5})
    row = fig.summary(res).splitlines()[-1]
    assert "cli map" in row and "1.80" in row and "1.5 s" in row and "2.7 s" in row
