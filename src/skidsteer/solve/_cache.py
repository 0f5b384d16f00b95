"""The on-disk cache of the compiled engine keyed on all of its source files.

numba keys a cached kernel on its own file's contents only, but the engine's kernels
inline functions of other files (:mod:`._laws`, :mod:`._arith`, and
:mod:`._kernels_implicit` and :mod:`._settle` inline :mod:`._engine`) and compile in
constants of :mod:`skidsteer.model.tyres`: an edit there alone would leave a stale kernel
in the cache. Importing this module (the kernel modules do, before they
define a kernel) makes every kernel of these files depend on the contents of all of
them. Imports numba and nothing of the package; without numba's cache internals (another
numba version) it changes nothing.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from numba.core import caching

_HERE = Path(__file__).resolve().parent
#: The files whose kernels share one source stamp.
FILES = ("_arith.py", "_cache.py", "_engine.py", "_kernels_implicit.py", "_laws.py",
         "_settle.py")
#: Other files of the package the kernels take constants from (``_laws.ROLLING_EPS`` is
#: :data:`skidsteer.model.tyres.ROLLING_EPS`), in the stamp too.
CONSTANT_FILES = (_HERE.parent / "model" / "tyres.py",)


def _stamp() -> bytes:
    h = hashlib.sha256()
    for name in FILES:
        h.update((_HERE / name).read_bytes())
    for path in CONSTANT_FILES:
        h.update(path.read_bytes())
    return h.digest()


class _EngineStamp:
    """Mixin: the source stamp of all :data:`FILES`, for functions defined in them."""

    def get_source_stamp(self):
        return _stamp()

    @classmethod
    def from_function(cls, py_func, py_file):
        p = Path(py_file).resolve()
        if p.parent != _HERE or p.name not in FILES:
            return None
        return super().from_function(py_func, py_file)


def _register() -> None:
    impl = getattr(caching, "CacheImpl", None)
    classes = getattr(impl, "_locator_classes", None)
    if classes is None or any(getattr(c, "_skidsteer", False) for c in classes):
        return
    # each of numba's locators (NUMBA_CACHE_DIR first, as numba orders them), with our stamp
    ours = [type("Engine" + base.__name__, (_EngineStamp, base), {"_skidsteer": True})
            for base in classes if issubclass(base, caching._SourceFileBackedLocatorMixin)]
    classes[:0] = ours


_register()
