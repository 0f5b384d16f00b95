"""No module of the package imports another module's private (underscore) name: a helper
two modules share lives in its package's ``internal.py`` under a plain name
(doc/develop.md, "Code structure"). Importing a private *module* (``from . import
_engine``) is allowed: the module itself is the internal unit."""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "skidsteer"

#: (importing module, name) pairs still allowed, and why (none so far)
ALLOWED: set[tuple[str, str]] = set()


def _private_imports(path: Path):
    tree = ast.parse(path.read_text(), str(path))
    for node in ast.walk(tree):
        if not isinstance(node, ast.ImportFrom):
            continue
        ours = node.level > 0 or (node.module or "").split(".")[0] == "skidsteer"
        if not ours:
            continue
        base = path.parent
        for _ in range(max(node.level - 1, 0)):
            base = base.parent
        for alias in node.names:
            name = alias.name
            if not name.startswith("_") or name.startswith("__"):
                continue
            target = base.joinpath(*(node.module or "").split(".")) if node.module else base
            if (target / f"{name}.py").exists() or (target / name).is_dir():
                continue                    # a private module, imported as a module
            yield node.lineno, f"{'.' * node.level}{node.module or ''}", name


def test_no_module_imports_another_modules_private_name():
    found = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        for line, module, name in _private_imports(path):
            if (rel, name) not in ALLOWED:
                found.append(f"{rel}:{line}: from {module} import {name}")
    assert not found, "private names imported across modules:\n" + "\n".join(found)


def test_the_checker_sees_a_private_import(tmp_path):
    # the check itself: a private name is found, a private module is not
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "_engine.py").write_text("")
    (pkg / "a.py").write_text("from .b import _helper, public\nfrom . import _engine\n")
    assert list(_private_imports(pkg / "a.py")) == [(1, ".b", "_helper")]
