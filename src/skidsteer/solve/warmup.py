"""Load the compiled engine ahead of time: :func:`warm_up`.

numba compiles each kernel on its first call (cached on disk, so only the first run on a
machine compiles); a long-running program or a benchmark calls this once at start.
"""

from __future__ import annotations

import numpy as np

__all__ = ["warm_up"]


def warm_up() -> None:
    """Compile (or load from the on-disk cache) every kernel of the engine on a tiny
    problem: the steady-state Newton solve (own starts or not), the RK4 and Rosenbrock
    batches, the paper's method by simulation and the map's bilinear queries, serial and
    parallel."""
    from ..model.robot import as_chassis
    from .backend import PARALLEL_MIN, bilinear_numba
    from .by_simulation import steady_state_by_simulation
    from .simulate import simulate_batch
    from .steady import solve_steady_state

    ch = as_chassis("utar")
    for n in (2, PARALLEL_MIN):
        v = np.linspace(-0.5, 0.5, n)
        solve_steady_state(ch, v, v[::-1], backend="numba")
        solve_steady_state(ch, v, v[::-1], backend="numba", guess=(0.1, 0.0, 0.0))
        simulate_batch(ch, (v, v[::-1]), 0.01, backend="numba", method="rk4")
        steady_state_by_simulation(ch, v, v[::-1], t_max=0.01, backend="numba")
    for n in (2, 8):                # the Rosenbrock kernel: serial and parallel
        v = np.linspace(-0.5, 0.5, n)
        simulate_batch(ch, (v, v[::-1]), 0.01, method="rodas4", backend="numba")
    table = np.zeros((3, 2, 2))
    grid = np.array([-0.5, 0.5, 1.0, -0.5, 0.5, 1.0])
    for n in (4, PARALLEL_MIN):
        q = np.linspace(-0.5, 0.5, n)
        bilinear_numba(q, q, grid, table, np.ones((2, 2), bool))
