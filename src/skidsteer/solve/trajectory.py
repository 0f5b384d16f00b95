"""The result of a time simulation: :class:`Trajectory`, and the sample-time grid.

Used by the dynamic model's integrators (:mod:`skidsteer.solve.simulate`) and by the
kinematic models (:mod:`skidsteer.kinematic`), which return the same object.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.errors import InputError

__all__ = ["Trajectory", "time_grid", "MAX_SAMPLES"]


_COLUMNS = ("t", "x", "y", "yaw", "V_F", "V_S", "yaw_rate")


@dataclass(frozen=True)
class Trajectory:
    """A simulated run, sampled at times ``t``.

    Arrays have shape (T,) for one robot, or (T, ...) for a batch.

    Attributes
    ----------
    t : s;  x, y : m, world position of the COG;  yaw : rad
    V_F, V_S : m/s, body-frame velocity of the COG;  yaw_rate : rad/s
    v1, v2 : m/s, side speeds applied over the step that starts at each sample
    success : bool;  status : int (0 ok, -1 failed);  message : str
    nfev : int, right-hand-side evaluations

    The integrator's record (None where it does not apply):

    integrator : str, ``"rk4"``, ``"rodas4"``, ``"rodas3"``, ``"solve_ivp/METHOD"`` or
        ``"exact-arc"`` (the kinematic models)
    backend : ``"numpy"`` or ``"numba"``, the path that integrated the batch
    rtol, atol : the error tolerances (-, and m/s or rad/s) of an adaptive integrator
    dt_max : s, the largest step of a fixed-step integrator (RK4)
    steps, rejected_steps : accepted and rejected steps (the Rosenbrock methods)
    model : str, the kinematic model's class name (``kinematic_simulate``)
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    V_F: np.ndarray
    V_S: np.ndarray
    yaw_rate: np.ndarray
    v1: np.ndarray
    v2: np.ndarray
    success: bool = True
    status: int = 0
    message: str = "ok"
    nfev: int = 0
    integrator: str | None = None
    backend: str = "numpy"
    rtol: float | None = None
    atol: float | None = None
    dt_max: float | None = None
    steps: int | None = None
    rejected_steps: int | None = None
    model: str | None = None

    @property
    def speed(self) -> np.ndarray:
        """COG speed ``sqrt(V_F^2 + V_S^2)``, m/s."""
        return np.hypot(self.V_F, self.V_S)

    @property
    def final_state(self) -> np.ndarray:
        """Body-frame state ``[x, y, yaw, V_F, V_S, yaw_rate]`` at the last sample."""
        return np.stack([a[-1] for a in (self.x, self.y, self.yaw, self.V_F, self.V_S,
                                          self.yaw_rate)])

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns ``t,x,y,yaw,V_F,V_S,yaw_rate`` (one robot only)."""
        if self.x.ndim != 1:
            raise InputError("trajectory", "columns() needs a single-robot trajectory",
                             self.x.shape)
        return {k: getattr(self, k) for k in _COLUMNS}

    def to_csv_text(self) -> str:
        """CSV text with the columns ``t,x,y,yaw,V_F,V_S,yaw_rate`` (SI units)."""
        cols = self.columns()
        lines = [",".join(_COLUMNS)]
        lines += [",".join(f"{v:.10g}" for v in row) for row in zip(*cols.values())]
        return "\n".join(lines) + "\n"

    def to_csv(self, path) -> None:
        """Write :meth:`to_csv_text` atomically to ``path``."""
        from ..base.io import atomic_write

        atomic_write(path, self.to_csv_text())


#: Most samples a simulation records (refused before anything is allocated).
MAX_SAMPLES = 10_000_000


def time_grid(duration: float, sample_dt: float, breakpoints=()) -> np.ndarray:
    """Sample times from 0 to ``duration`` every ``sample_dt``, plus every breakpoint, s.

    At most :data:`MAX_SAMPLES` samples; more is an :class:`InputError`.
    """
    ratio = duration / sample_dt
    if not ratio <= MAX_SAMPLES:
        raise InputError("duration / sample_dt", f"would record more than {MAX_SAMPLES} "
                         "samples; use a longer sample_dt", f"{duration:g} / {sample_dt:g}")
    n = max(1, int(math.ceil(ratio - 1e-9)))
    grid = np.linspace(0.0, duration, n + 1)
    extra = [b for b in breakpoints if 0.0 < b < duration]
    if extra:
        grid = np.union1d(grid, extra)
        keep = np.concatenate([[True], np.diff(grid) > 1e-12 * max(duration, 1.0)])
        grid = grid[keep]
    return grid
