"""Bad input and holes of the quasi-kinematic map and its inverse (skidsteer.kinematic.qkmap,
.inverse): each message exactly (field, rule, value; doc/develop.md), through the public
calls only (the two modules are being rewritten around one Newton kernel, issue 23)."""

import numpy as np
import pytest

from skidsteer.base.errors import InputError, SolverError
from skidsteer.kinematic.inverse import inverse_steady_state, map_inverse
from skidsteer.kinematic.qkmap import SteadyStateMap

ax = np.linspace(-0.5, 0.5, 3)
Z = np.zeros((3, 3))
C = np.ones((3, 3), bool)


def mk(**kw):
    """A 3 x 3 map of zeros on [-0.5, 0.5]^2 m/s (fields overridden by ``kw``)."""
    d = dict(v1=ax, v2=ax, V_F=Z, V_S=Z, yaw_rate=Z, converged=C)
    d.update(kw)
    return SteadyStateMap(**d)


m = mk()
#: the corner node (-0.5, -0.5) did not converge: the cell at it has no twist
holes = mk(converged=np.array([[0, 1, 1], [1, 1, 1], [1, 1, 1]], bool))

CASES = {
    "shape": (lambda: mk(V_F=np.zeros((2, 3))),
        InputError, "V_F: must have shape (len(v1), len(v2)) = (3, 3) (got (2, 3))"),
    "shape-residual": (lambda: mk(residual=np.zeros(3)),
        InputError, "residual: must have shape (len(v1), len(v2)) = (3, 3) (got (3,))"),
    "nan-converged": (lambda: mk(V_S=np.full((3, 3), np.nan)),
        InputError, "V_S: must be finite where converged is true"),
    "method": (lambda: SteadyStateMap.build("utar", ax, ax, method="guess"),
        InputError, "method: must be 'solve' or 'simulate' (got 'guess')"),
    "grid": (lambda: mk(v1=np.array([0.0]), V_F=np.zeros((1,3)), V_S=np.zeros((1,3)), yaw_rate=np.zeros((1,3)), converged=np.ones((1,3),bool)).measure_error("utar"),
        InputError, "grid: needs at least 2 x 2 points to estimate the error (got (1, 3))"),
    "no-robot": (lambda: m.measure_error(),
        InputError, "robot: this map carries no robot; pass one"),
    "format": (lambda: m.render("xml"),
        InputError, "format: must be 'table', 'csv' or 'json' (got 'xml')"),
    "nan-query-array": (lambda: m.twist(np.array([0.0, np.nan]), np.zeros(2)),
        InputError, "v1: must be finite (no NaN or inf) (got [0.0, nan])"),
    "outside-v2": (lambda: m.twist(0.0, -0.7),
        InputError, "v2: is outside the map's grid [-0.5, 0.5] m/s (use bounds='clip' to hold the edge value) (got -0.7)"),
    "outside-v2-array": (lambda: m.twist(np.zeros(2), np.array([0.0, 0.9])),
        InputError, "v2: is outside the map's grid [-0.5, 0.5] m/s (use bounds='clip' to hold the edge value) (got 0.9)"),
    "bounds": (lambda: m.twist(0.0, 0.0, bounds="wrap"),
        InputError, "bounds: must be 'error' or 'clip' (got 'wrap')"),
    "bounds-array": (lambda: m.twist(np.zeros(2), np.zeros(2), bounds="wrap"),
        InputError, "bounds: must be 'error' or 'clip' (got 'wrap')"),
    "hole": (lambda: holes.twist(-0.4, -0.4),
        SolverError, "the map has no converged steady state next to v1=-0.4, v2=-0.4 m/s"),
    "hole-kernel": (lambda: holes.twist(np.r_[np.full(4999, 0.4), -0.4],
                                        np.r_[np.full(4999, 0.1), -0.4]),
                    SolverError, "the map has no converged steady state next to v1=-0.4, "
                    "v2=-0.4 m/s"),
    "outside-kernel": (lambda: m.twist(np.zeros(5000), np.r_[np.zeros(4999), 0.9]),
                       InputError, "v2: is outside the map's grid [-0.5, 0.5] m/s (use "
                       "bounds='clip' to hold the edge value) (got 0.9)"),
    "hole-array": (lambda: holes.twist(np.array([0.4, -0.4]), np.array([0.1, -0.4])),
        SolverError, "the map has no converged steady state next to v1=-0.4, v2=-0.4 m/s"),
    "quantity": (lambda: m.render("table", quantity="speed"),
        InputError, "quantity: must be one of V_F, V_S, yaw_rate (got 'speed')"),
    "axis-empty": (lambda: mk(v1=np.array([]), V_F=np.zeros((0,3)), V_S=np.zeros((0,3)), yaw_rate=np.zeros((0,3)), converged=np.zeros((0,3),bool)),
        InputError, "v1: must have at least one value"),
    "axis-nan": (lambda: mk(v1=np.array([0, np.nan, 1.0])),
        InputError, "v1: must be finite (no NaN or inf) (got [0.0, nan, 1.0])"),
    "axis-decreasing": (lambda: mk(v1=ax[::-1]),
        InputError, "v1: must be strictly increasing (got [0.5, 0.0, -0.5])"),
    "axis-uneven": (lambda: mk(v1=np.array([0.0, 0.1, 0.3])),
        InputError, "v1: must be evenly spaced (a regular grid) (got [0.0, 0.1, 0.3])"),
    "inv-yaw-nan": (lambda: inverse_steady_state("utar", 0.1, float("nan")),
        InputError, "yaw_rate: must be finite (no NaN or inf)"),
    "inv-yaw-big": (lambda: inverse_steady_state("utar", 0.1, 2e4),
        InputError, "yaw_rate: must be within +-10000 rad/s (got 20000.0)"),
    "inv-broadcast": (lambda: inverse_steady_state("utar", [0.1, 0.2], [0.1, 0.2, 0.3]),
        InputError, "yaw_rate: must broadcast against V_F (2,) (got (3,))"),
    "inv-max-iter": (lambda: inverse_steady_state("utar", 0.1, 0.1, max_iter=0),
        InputError, "max_iter: must be a whole number >= 1 (got 0)"),
    "inv-guess": (lambda: inverse_steady_state("utar", [0.1, 0.2], 0.1, guess=([1, 2, 3], 0, 0)),
        InputError, "guess: must be three arrays (v1, v2, V_S) that broadcast against the request (2,)"),
    "inv-guess-nan": (lambda: inverse_steady_state("utar", 0.1, 0.1, guess=(np.nan, 0, 0)),
        InputError, "guess: must be finite"),
    "inv-saturate": (lambda: inverse_steady_state("utar", 0.1, 0.1, saturate=True),
        InputError, "saturate: needs v_max"),
    "map-inv-small": (lambda: map_inverse(mk(v1=np.array([0.0]), V_F=np.zeros((1,3)), V_S=np.zeros((1,3)), yaw_rate=np.zeros((1,3)), converged=np.ones((1,3),bool)), 0.1, 0.1),
        InputError, "map: needs at least 2 x 2 grid points to be inverted (got (1, 3))"),
    "inv-vmax": (lambda: inverse_steady_state("utar", 0.1, 0.1, v_max=-1),
        InputError, "v_max: must be > 0 (got -1)"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_message_exactly(case, monkeypatch):
    # the "-kernel" cases query 5000 points: with the auto threshold at 4096 they reach the
    # compiled path whatever the tuned default (AUTO_MIN["queries"])
    from skidsteer.solve import backend

    monkeypatch.setitem(backend.AUTO_MIN, "queries", 4096)
    call, kind, message = CASES[case]
    with pytest.raises(kind) as e:
        call()
    assert type(e.value) is kind and str(e.value) == message


def test_a_hole_gives_nan_when_not_strict():
    # strict=False: NaN where a cell touches a node that did not converge, values elsewhere
    # (the map is zero at every converged node, so the far corner cell interpolates to 0)
    got = holes.twist(np.array([-0.45, 0.45]), np.array([-0.45, 0.45]), strict=False)
    for q in got:
        assert np.isnan(q[0]) and q[1] == 0.0
