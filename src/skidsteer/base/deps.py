"""Optional third-party packages: one place that says which extra installs each.

The core (models, solvers, maps, calibration fits) needs numpy, scipy, click, rich and
pydantic. The rest is optional, grouped in extras of ``pyproject.toml``:

========================  ===========================  ===================================
package                   extra                        needed for
========================  ===========================  ===================================
xacro                     ``skidsteer[urdf]``          robots from ``.xacro`` files
rosbags                   ``skidsteer[ros]``           reading ROS 1/2 bags (calibration)
ruamel.yaml               ``skidsteer[ros]``           ros2_control YAML (export)
jinja2, matplotlib        ``skidsteer[report]``        the HTML report, figures, plots
numba                     ``skidsteer[fast]``          compiled kernels (optional speed)
========================  ===========================  ===================================

:func:`require` imports one of them or raises :class:`MissingDependency` (an
:class:`~skidsteer.base.errors.InputError`, so the command line prints it on one line and
exits with status 2) naming the package, what it is needed for and the install command.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import InputError

__all__ = ["MissingDependency", "EXTRAS", "require"]

#: importable module -> (distribution name on PyPI, extra of skidsteer that installs it)
EXTRAS: dict[str, tuple[str, str]] = {
    "xacro": ("xacro", "urdf"),
    "rosbags": ("rosbags", "ros"),
    "ruamel.yaml": ("ruamel.yaml", "ros"),
    "jinja2": ("jinja2", "report"),
    "matplotlib": ("matplotlib", "report"),
    "numba": ("numba", "fast"),
}


class MissingDependency(InputError):
    """An optional package a feature needs is not installed.

    Attributes (besides :class:`InputError`'s): ``package`` (the distribution) and
    ``extra`` (the skidsteer extra that installs it).
    """

    def __init__(self, package: str, extra: str, purpose: str):
        self.package = package
        self.extra = extra
        super().__init__(package, f"is needed {purpose} and is not installed",
                         hint=f"pip install 'skidsteer[{extra}]'")


def require(module: str, purpose: str) -> ModuleType:
    """Import ``module`` (a key of :data:`EXTRAS`, or a submodule of one) or raise
    :class:`MissingDependency`; ``purpose`` completes "is needed ..." ("to expand .xacro
    files").

    >>> require("json.decoder", "for nothing").__name__   # any importable module works
    'json.decoder'
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = next((k for k in EXTRAS if module == k or module.startswith(k + ".")), None)
        if top is None or not _is_missing(exc, top):
            raise
        package, extra = EXTRAS[top]
        raise MissingDependency(package, extra, purpose) from None


def _is_missing(exc: ImportError, top: str) -> bool:
    """The ImportError is that ``top`` (or its parent package) is absent, not a failure
    inside an installed package."""
    name = getattr(exc, "name", None) or ""
    return name == "" or top == name or top.startswith(name + ".") or name.startswith(top)
