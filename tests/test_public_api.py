"""The public API is pinned: ``skidsteer.__all__`` and the signature of every public name
(tests/data/public_api.txt). A change to it is deliberate: regenerate the file with

    python tests/test_public_api.py --update

review the diff, and say what changed in CHANGELOG.md."""

import dataclasses
import inspect
import sys
from pathlib import Path

SNAPSHOT = Path(__file__).parent / "data" / "public_api.txt"
ROOT = Path(__file__).resolve().parents[1]


def _sig(obj) -> str:
    """The call signature without annotations (names, kinds, defaults: what callers use)."""
    sig = inspect.signature(obj)
    params = [p.replace(annotation=inspect.Parameter.empty) for p in sig.parameters.values()]
    return str(sig.replace(parameters=params, return_annotation=inspect.Signature.empty))


def describe() -> str:
    """One line per public name: its kind and signature (a dataclass: its fields)."""
    if str(ROOT / "src") not in sys.path:
        sys.path.insert(0, str(ROOT / "src"))
    import skidsteer

    lines = [f"__all__ = {sorted(skidsteer.__all__)}"]
    for name in skidsteer.__all__:
        obj = getattr(skidsteer, name)
        if inspect.isclass(obj):
            bases = ", ".join(b.__name__ for b in obj.__bases__)
            if dataclasses.is_dataclass(obj):
                fields = ", ".join(f.name for f in dataclasses.fields(obj))
                lines.append(f"class {name}({bases}): fields {fields}")
            else:
                try:
                    sig = _sig(obj)
                except (TypeError, ValueError):
                    sig = "(...)"
                lines.append(f"class {name}({bases}){sig}")
        elif callable(obj):
            lines.append(f"def {name}{_sig(obj)}")
        else:
            lines.append(f"{name}: {type(obj).__name__}")
    return "\n".join(lines) + "\n"


def test_public_api_is_the_pinned_one():
    got, want = describe(), SNAPSHOT.read_text()
    if got != want:
        import difflib

        diff = "".join(difflib.unified_diff(want.splitlines(True), got.splitlines(True),
                                            "pinned", "now"))
        raise AssertionError("the public API changed (python tests/test_public_api.py "
                             f"--update, then CHANGELOG.md):\n{diff}")


def test_every_public_name_is_documented():
    import skidsteer

    for name in skidsteer.__all__:
        obj = getattr(skidsteer, name)
        if callable(obj):
            assert (obj.__doc__ or "").strip(), f"{name} has no docstring"


def test_version_is_written_once():
    # pyproject reads the version from skidsteer.__version__ (setuptools dynamic)
    import skidsteer

    text = (ROOT / "pyproject.toml").read_text()
    assert 'dynamic = ["version"]' in text
    assert 'version = { attr = "skidsteer.__version__" }' in text
    assert "\nversion = " not in text.split("[tool.setuptools.dynamic]")[0]
    assert skidsteer.__version__.count(".") == 2


def test_error_classes():
    # a numerical failure is a RuntimeError, bad input a ValueError (both SkidsteerError)
    import skidsteer as ss

    assert issubclass(ss.SolverError, RuntimeError) and issubclass(ss.SolverError,
                                                                   ss.SkidsteerError)
    assert issubclass(ss.InputError, ValueError) and issubclass(ss.InputError,
                                                                ss.SkidsteerError)


if __name__ == "__main__" and sys.argv[1:] == ["--update"]:
    SNAPSHOT.write_text(describe())
    print(f"wrote {SNAPSHOT}")
