"""The map's scalar query: one closure a control loop calls with two Python floats
(:meth:`skidsteer.kinematic.qkmap.SteadyStateMap.twist`, issue 23's < 1 us).

:func:`scalar_twist` builds it over a table of per-cell corners. It does the cell search
of ``SteadyStateMap._cell`` and the bilinear arithmetic of
:func:`skidsteer.solve._arith.bilinear_cell3` written out in its body (the same
operations in the same order, so the same bits as the numpy and compiled paths; a test
pins it): a call of the shared function and the unpacking of its corner tuples took about
a third of a query.
"""

from __future__ import annotations

import math

__all__ = ["scalar_twist"]


def scalar_twist(cells, lo1, hi1, lo2, hi2, st1, st2, n1, n2, checked):
    """The scalar query of a map with ``n1 x n2`` grid points (both at least 2) on the
    regular axes ``lo1 .. hi1`` and ``lo2 .. hi2`` (m/s) of steps ``st1``, ``st2`` (m/s).

    ``cells``: a flat list, row-major over the ``(n1 - 1) x (n2 - 1)`` cells, of each
    cell's corners as one 12-tuple of floats ``(*c00, *c01, *c10, *c11)`` (each corner
    ``(V_F, V_S, yaw_rate)``, m/s, m/s, rad/s; ``c01`` the corner at ``(i, j + 1)``), or
    None where a corner did not converge. ``checked(v1, v2, bounds=, strict=)``: the
    map's checked method, which answers every call the closure does not.

    The closure ``twist(v1, v2, bounds="error", strict=True)`` answers two floats
    inside the grid (bounds included) in a cell whose corners converged, with
    ``bounds="error"``; anything else (ints, NaN, outside, a cell next to an unconverged
    point, ``bounds="clip"``) goes to ``checked``, with its checks and messages. Its
    ``bounds`` and ``strict`` may also be given by position (the method's are
    keyword-only: a keyword-only default makes every call of a Python function about
    0.1 us dearer, measured on CPython 3.11); the index is ``math.floor`` of the
    position (``int()`` of a non-negative float, the same integer, costs 0.15 us more).
    """
    m1, m2, w = n1 - 2, n2 - 2, n2 - 1
    floor = math.floor

    def twist(v1, v2, bounds="error", strict=True):
        if type(v1) is float and type(v2) is float and bounds == "error" \
                and lo1 <= v1 <= hi1 and lo2 <= v2 <= hi2:          # False for NaN
            p = (v1 - lo1) / st1
            i = floor(p)                                        # p >= 0
            if i > m1:
                i = m1
            q = (v2 - lo2) / st2
            j = floor(q)
            if j > m2:
                j = m2
            c = cells[i * w + j]
            if c is not None:
                # _arith.bilinear_cell3, the same operations in the same order
                f00, s00, r00, f01, s01, r01, f10, s10, r10, f11, s11, r11 = c
                fi = p - i
                fj = q - j
                gi = 1 - fi
                gj = 1 - fj
                w00 = gi * gj
                w01 = gi * fj
                w10 = fi * gj
                w11 = fi * fj
                return (w00 * f00 + w01 * f01 + w10 * f10 + w11 * f11,
                        w00 * s00 + w01 * s01 + w10 * s10 + w11 * s11,
                        w00 * r00 + w01 * r01 + w10 * r10 + w11 * r11)
        return checked(v1, v2, bounds=bounds, strict=strict)

    return twist
