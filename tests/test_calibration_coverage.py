"""Coverage of the stated uncertainties (issue 14, "Honest uncertainties").

Simulated logs (skidsteer.calibration.synthetic) of 25 robots with known, different
parameters (U.T.A.R.'s size, MODEL.md; wheelbase, COG, friction and slip stiffness varied),
heavy-tailed noise on twist and wheel speeds, 5 % gross localisation outliers, transients at
window edges that the steady-window detector lets through, slip stiffness unknown to the
fit (held at U.T.A.R.'s 5000 N s/m while the truth is 3000-8000). One-sigma intervals must
hold the truth in about 68 % of the robots for b_eq and for every fitted dynamic parameter
(issue 20: 58-78 %). The full study (150 robots a seed, several seeds and conditions) is
``benchmarks/calibration.py --coverage``; its table is in doc/calibration.md.
"""

import numpy as np

from skidsteer.calibration.synthetic import coverage_study

#: Robots of the study (about 0.4 s each): few enough to keep the test fast.
N_ROBOTS = 25


def test_one_sigma_intervals_cover_the_truth():
    res = coverage_study(N_ROBOTS, seed=0)
    cov, n = res["coverage"], res["n"]
    assert set(cov) >= {"b_eq", "wheelbase", "cog_position", "friction"}
    # reference: a one-sigma interval holds the truth with probability 0.683; over 25
    # robots the fraction has the binomial standard error sqrt(0.683 0.317 / 25) = 0.093,
    # so each parameter must lie within two of them: 0.49-0.87
    for name, c in cov.items():
        assert n[name] >= 0.8 * N_ROBOTS, (name, n[name])     # fitted, not held, in most logs
        assert 0.49 <= c <= 0.87, (name, c, n[name])
    # pooled over the parameters (4 x 25 z, correlated within a robot) the band
    # 58-78 % holds as it did per parameter with 100 robots
    z = np.abs(np.concatenate(list(res["z"].values())))
    assert 0.58 <= np.mean(z < 1) <= 0.78, np.mean(z < 1)
    # intervals that cover because they are huge would pass the above: the typical error
    # is of the order of the stated sigma (median |z| of a normal is 0.674; the median of 25
    # has a standard error of about 1 / (2 x 0.64 x 5) = 0.16)
    assert 0.5 <= np.median(z) <= 0.85, np.median(z)
    for name, zk in res["z"].items():
        assert 0.35 <= np.median(np.abs(zk)) <= 1.0, name
