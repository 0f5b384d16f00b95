"""Prediction bands of the equivalent drive when the robot's parameters are uncertain.

The prediction from dimensions (:func:`skidsteer.kinematic.equivalent.equivalent_drive`)
needs ``mu0``, the COG position and the rest, which are rarely known well. :func:`equivalent_band`
draws ``n`` robots with the uncertain parameters varied (uniform on ``[lo, hi]``, or a normal
of mean ``(lo + hi)/2`` and standard deviation ``(hi - lo)/4`` truncated to ``[lo, hi]``, i.e.
``[lo, hi]`` is its +-2 sigma range), solves the spin-in-place steady state of the whole fleet
in one call of :func:`skidsteer.solve.steady.solve_steady_state` (eq. 3.1; a :class:`Chassis`
with a batch axis) and reports the median and the central band (default 90 %) of
``b_eq = 2 s / phi'`` (eq. 3.2) and ``chi = b_eq / track``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..base.errors import MAX_DRAWS, InputError, check_finite, check_int, check_seed
from ..model.robot import ROBOT_KEYS, Robot

__all__ = ["equivalent_band", "EquivalentBand", "parse_vary", "DISTRIBUTIONS"]

DISTRIBUTIONS = ("uniform", "normal")


def parse_vary(specs) -> dict[str, tuple[float, float]]:
    """``["friction=0.4:0.9", ...]`` -> ``{"friction": (0.4, 0.9), ...}``."""
    out: dict[str, tuple[float, float]] = {}
    for spec in specs:
        name, sep, rng = str(spec).partition("=")
        lo_s, sep2, hi_s = rng.partition(":")
        name = name.strip()
        if not sep or not sep2:
            raise InputError("--vary", "must look like NAME=LO:HI (e.g. friction=0.4:0.9)",
                             spec)
        try:
            lo, hi = float(lo_s), float(hi_s)
        except ValueError:
            raise InputError("--vary", "LO and HI must be numbers", spec) from None
        if name in out:
            raise InputError("--vary", "names a parameter twice", name)
        out[name] = (lo, hi)
    return out


@dataclass(frozen=True)
class EquivalentBand:
    """Outcome of :func:`equivalent_band`.

    Attributes
    ----------
    robot : the nominal robot;  vary : name -> (lo, hi);  distribution, n, seed, level
    spin_speed : m/s;  samples : dict name -> drawn values (n,)
    b_eq : ndarray (n,), m;  chi : ndarray (n,)  (NaN where the solver did not converge)
    n_failed : robots whose steady state did not converge (left out of the band)
    """

    robot: Robot
    vary: dict
    distribution: str
    n: int
    seed: int
    level: float
    spin_speed: float
    samples: dict
    b_eq: np.ndarray
    chi: np.ndarray
    n_failed: int

    def summary(self, name: str) -> dict:
        """``median`` and the band ``low``, ``high`` of ``b_eq`` (m) or ``chi``."""
        x = getattr(self, name)
        x = x[np.isfinite(x)]
        a = (1 - self.level) / 2
        lo, med, hi = np.quantile(x, [a, 0.5, 1 - a])
        return {"median": float(med), "low": float(lo), "high": float(hi)}

    def to_dict(self) -> dict:
        return {"robot": self.robot.name, "vary": {k: list(v) for k, v in self.vary.items()},
                "distribution": self.distribution, "n": self.n, "seed": self.seed,
                "level": self.level, "spin_speed": self.spin_speed,
                "b_eq": self.summary("b_eq"), "chi": self.summary("chi"),
                "n_failed": self.n_failed}

    def text(self) -> str:
        spec = ", ".join(f"{k} {lo:g} to {hi:g}" for k, (lo, hi) in self.vary.items())
        b, c = self.summary("b_eq"), self.summary("chi")
        pct = f"{100 * self.level:g} %"
        return "\n".join([
            f"robot {self.robot.name}: {self.n} robots, {spec} ({self.distribution}, seed "
            f"{self.seed})",
            f"spin in place (v1 = -{self.spin_speed:g}, v2 = +{self.spin_speed:g} m/s):",
            f"  b_eq median {b['median']:.4f} m, {pct} band {b['low']:.4f} to {b['high']:.4f} m",
            f"  chi  median {c['median']:.4f}, {pct} band {c['low']:.4f} to {c['high']:.4f}",
        ] + ([f"  {self.n_failed} robots did not converge (left out)"] if self.n_failed else []))


def equivalent_band(robot, vary: dict, *, n: int = 2000, distribution: str = "uniform",
                    seed: int = 0, level: float = 0.90, spin_speed: float = 0.25,
                    backend: str = "auto") -> EquivalentBand:
    """Median and band of ``b_eq`` (m) and ``chi`` at spin in place over uncertain parameters.

    Parameters
    ----------
    robot : Robot, preset name or TOML path (the nominal values of what is not varied)
    vary : dict parameter name -> (lo, hi) in its unit (:data:`skidsteer.model.robot.
        ROBOT_KEYS`: mass kg, yaw_inertia kg m^2, track m, wheelbase m, cog_position,
        friction, slip_stiffness N s/m)
    n : robots drawn;  distribution : ``"uniform"`` or ``"normal"`` (module docstring)
    seed : of ``numpy.random.default_rng``;  level : of the central band, in (0, 1)
    spin_speed : float, m/s, side speed of the spin in place
    """
    from ..model.chassis import Chassis
    from ..solve.steady import solve_steady_state

    rob = Robot.load(robot)
    n = check_int("samples", n, minimum=10, maximum=MAX_DRAWS)
    seed = check_seed("seed", seed)
    spin_speed = check_finite("spin_speed", spin_speed, positive=True)
    level = check_finite("level", level, positive=True)
    if not level < 1:
        raise InputError("level", "must be between 0 and 1", level)
    if distribution not in DISTRIBUTIONS:
        raise InputError("distribution", "must be 'uniform' or 'normal'", distribution)
    if not vary:
        raise InputError("vary", "must name at least one parameter (NAME=LO:HI)")
    for k, (lo, hi) in vary.items():
        if k not in ROBOT_KEYS[1:]:
            raise InputError("--vary", "is not a robot parameter", k,
                             hint="choose from " + ", ".join(ROBOT_KEYS[1:]))
        check_finite(f"--vary {k}", lo)
        check_finite(f"--vary {k}", hi)
        if not lo < hi:
            raise InputError(f"--vary {k}", "must have LO < HI", (lo, hi))
        for v in (lo, hi):      # the ends must be valid robots (Robot checks the ranges)
            try:
                rob.replace(**{k: v})
            except InputError as exc:
                raise InputError(f"--vary {k}", exc.rule, v) from None
    rng = np.random.default_rng(seed)
    samples = {}
    for k, (lo, hi) in vary.items():
        if distribution == "uniform":
            samples[k] = rng.uniform(lo, hi, n)
        else:
            from scipy.stats import truncnorm

            samples[k] = truncnorm.rvs(-2, 2, loc=(lo + hi) / 2, scale=(hi - lo) / 4, size=n,
                                       random_state=rng)
    robots = [rob.replace(**{k: float(v[i]) for k, v in samples.items()}) for i in range(n)]
    fleet = Chassis.stack([r.chassis() for r in robots])
    st = solve_steady_state(fleet, -spin_speed, spin_speed, backend=backend)
    ok = np.asarray(st.converged) & np.isfinite(st.yaw_rate)
    b_eq = np.where(ok, 2 * spin_speed / np.where(ok, st.yaw_rate, 1.0), np.nan)
    tracks = np.array([r.track for r in robots])
    return EquivalentBand(rob, dict(vary), distribution, n, int(seed), float(level),
                          spin_speed, samples, b_eq, b_eq / tracks,
                          int(np.count_nonzero(~ok)))
