"""Helpers shared by the test modules (imported as ``helpers``: pytest puts tests/ on the
path). Fixtures live in conftest.py."""

import os
import select
import subprocess
import sys

#: A valid eight-key robot file (U.T.A.R.'s numbers, MODEL.md "The reference robot").
GOOD_ROBOT = """\
name = "test robot"
mass = 60.0
yaw_inertia = 2.0
track = 0.5
wheelbase = 0.4
cog_position = 0.54
friction = 0.61
slip_stiffness = 5000.0
"""


def run_skidsteer(args, cwd, *, terminal: bool, timeout: float = 300):
    """Run ``skidsteer ARGS`` in a fresh process with standard error on a pseudo-terminal
    (``terminal``) or a pipe; return (status, stdout, what standard error received)."""
    env = {**os.environ, "TERM": "xterm", "COLUMNS": "100"}
    cmd = [sys.executable, "-m", "skidsteer", *map(str, args)]
    if not terminal:
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, env=env,
                              timeout=timeout)
        return proc.returncode, proc.stdout, proc.stderr
    master, slave = os.openpty()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave, cwd=cwd, env=env)
    os.close(slave)
    chunks = []
    while True:
        ready, _, _ = select.select([master], [], [], timeout)
        if not ready:
            break
        try:
            data = os.read(master, 65536)
        except OSError:          # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    out, _ = proc.communicate(timeout=timeout)
    os.close(master)
    return proc.returncode, out.decode(), b"".join(chunks).decode("utf-8", "replace")


def reference_twist(qmap, v1, v2):
    """Bilinear interpolation of a map's node values by scipy's ``RegularGridInterpolator``:
    a second implementation to hold :meth:`SteadyStateMap.twist` against (MODEL.md
    section 3 interpolates the steady states between the grid's side-speed pairs).
    Returns (V_F, V_S, yaw_rate) in m/s, m/s, rad/s."""
    import numpy as np
    from scipy.interpolate import RegularGridInterpolator

    pts = np.stack(np.broadcast_arrays(np.asarray(v1, float), np.asarray(v2, float)), -1)
    return tuple(RegularGridInterpolator((qmap.v1, qmap.v2), getattr(qmap, k),
                                         method="linear")(pts)
                 for k in ("V_F", "V_S", "yaw_rate"))


def reference_map_error(qmap, robot):
    """Largest |bilinear - direct| per quantity at the cell centres and edge midpoints,
    with the bilinear values from :func:`reference_twist` (not from the map's own
    ``twist``) and the direct values from ``solve_steady_state`` (eq. 3.1)."""
    import numpy as np
    from skidsteer.solve.steady import solve_steady_state

    m1 = np.concatenate([qmap.v1, 0.5 * (qmap.v1[1:] + qmap.v1[:-1])])
    m2 = np.concatenate([qmap.v2, 0.5 * (qmap.v2[1:] + qmap.v2[:-1])])
    Q1, Q2 = np.meshgrid(m1, m2, indexing="ij")
    st = solve_steady_state(robot, Q1, Q2)
    assert st.success, st.message
    return {k: float(np.abs(g - getattr(st, k)).max())
            for k, g in zip(("V_F", "V_S", "yaw_rate"), reference_twist(qmap, Q1, Q2))}


def raises_exactly(call, message):
    """Call ``call()``: it must raise skidsteer's InputError whose text is ``message``,
    exactly (the tests of each module's message table)."""
    import pytest

    from skidsteer.base.errors import InputError

    with pytest.raises(InputError) as e:
        call()
    assert str(e.value) == message
