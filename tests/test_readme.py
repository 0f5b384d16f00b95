"""The README stays true: its opening commands and its Python examples run."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_opens_with_the_two_commands():
    text = README.read_text()
    block = re.search(r"```bash\n(.*?)```", text, re.S).group(1).strip().splitlines()
    assert block[0].startswith('pip install -e ".[report]" && skidsteer verify')
    assert block[1].startswith('pip install -e ".[test]" && python -m pytest')
    ci = (README.parent / ".ci" / "run").read_text()
    # CI runs the README's test command verbatim, as its last line (after the lint, type,
    # mutation, minimum-version and benchmark checks), so its summary closes the log
    command = block[1].split("#")[0].strip()
    lines = [ln.strip() for ln in ci.splitlines() if ln.strip()]
    assert lines[-1] == command


def test_python_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for code in re.findall(r"```python\n(.*?)```", README.read_text(), re.S):
        exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    assert (tmp_path / "utar_map.json").exists()
