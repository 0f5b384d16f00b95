"""Online adaptation (skidsteer.calibration.online.OnlineCalibrator): the specified
algorithm step by step, convergence on a simulated protocol run, and the consistency
monitor on simulated and real terrain changes."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from skidsteer.base.errors import InputError
from skidsteer.calibration.online import (DEFAULT_ONLINE_CONFIG, OnlineCalibrator,
                                          OnlineConfig, prior_from_fit, prior_from_robot,
                                          residual_sigma, run_online)

DATA = Path(__file__).parent / "data" / "drive"


def test_one_update_follows_the_specification():
    # the online-adaptation specification, steps 1-4, evaluated by hand for one update
    cfg = OnlineConfig(b_prior=0.8, b_prior_sigma=0.1, gain_prior=1.0, gain_prior_sigma=0.1,
                       q_k=0.01, q_g=0.001, sigma_r=0.05, sigma_v=0.04, dv_min=0.05,
                       v_min=0.05, tau=2.0, nis_threshold=4.0)
    cal = OnlineCalibrator(cfg)
    assert cal.state.k == 1 / 0.8 and cal.state.P_k == pytest.approx((0.1 / 0.64) ** 2)
    holds = cal.update(0.2, 0.6, 0.4, 0.1, v_x=0.35)
    Pk = (0.1 / 0.64) ** 2 + 0.01 * 0.1
    dv = 0.4
    e = 0.4 - 1.25 * dv
    S = dv * dv * Pk + 0.05 ** 2
    K = Pk * dv / S
    a = 0.05
    assert cal.state.k == pytest.approx(1.25 + K * e, rel=1e-15)
    assert cal.state.P_k == pytest.approx((1 - K * dv) * Pk, rel=1e-15)
    assert cal.m_r == pytest.approx(1 + a * (e * e / S - 1), rel=1e-15)
    Pg = 0.01 + 0.001 * 0.1
    vm = 0.4
    e = 0.35 - vm
    S = vm * vm * Pg + 0.04 ** 2
    K = Pg * vm / S
    assert cal.gain == pytest.approx(1 + K * e, rel=1e-15)
    assert cal.state.P_g == pytest.approx((1 - K * vm) * Pg, rel=1e-15)
    assert cal.m_v == pytest.approx(1 + a * (e * e / S - 1), rel=1e-15)
    assert holds == (cal.m_r <= 4 and cal.m_v <= 4)
    assert cal.t == pytest.approx(0.1) and cal.n == 1
    assert cal.sigma_b == pytest.approx(math.sqrt(cal.state.P_k) / cal.state.k ** 2)


def test_skipped_channels_and_bad_updates():
    cal = OnlineCalibrator(b_prior=1.0)
    k0, g0, pk0 = cal.state.k, cal.gain, cal.state.P_k
    cal.update(0.5, 0.52, 0.0, 0.02)          # |dv| < dv_min, no v_x: only the time update
    assert cal.state.k == k0 and cal.gain == g0
    assert cal.state.P_k == pytest.approx(pk0 + DEFAULT_ONLINE_CONFIG.q_k * 0.02)
    before = (cal.state.k, cal.state.P_k, cal.state.g, cal.state.m_r, cal.t, cal.n)
    for args in ((math.nan, 0.1, 0.0, 0.02), (0.1, 0.1, math.inf, 0.02), (0.1, 0.1, 0.0, 0.0),
                 (0.1, 0.1, 0.0, -1.0), (0.1, 0.2, 0.0, 0.02, math.inf)):
        with pytest.raises(InputError):
            cal.update(*args)
    assert (cal.state.k, cal.state.P_k, cal.state.g, cal.state.m_r, cal.t, cal.n) == before
    with pytest.raises(InputError, match="b_prior"):
        OnlineConfig(b_prior=-1.0)
    with pytest.raises(InputError, match="q_k"):
        OnlineConfig(q_k=math.nan)


@pytest.fixture(scope="module")
def protocol_run():
    from skidsteer.calibration.gyro import aligned_stream, gyro_windows
    from skidsteer.calibration.fits import fit_equivalent
    from skidsteer.calibration.protocol import make_protocol, simulate_protocol

    p = make_protocol("husky", duration=600, seed=5)
    log = simulate_protocol("husky", p, seed=2, gyro_bias=0.01, gyro_delay=0.03)
    t, vl, vr, y, _ = aligned_stream(log)
    batch = fit_equivalent(gyro_windows(log)).parameters["b_eq"]
    return t, vl, vr, y, batch


def test_converges_within_3_percent_in_30_s(protocol_run):
    t, vl, vr, y, batch = protocol_run
    # the physics prior (equivalent drive of the Husky's steady states), and a prior 20 %
    # off: both within 3 % of the batch fit of the whole run after 30 s (issue 20's goal)
    for cfg in (prior_from_robot("husky"),
                DEFAULT_ONLINE_CONFIG.replace(b_prior=0.8 * batch, b_prior_sigma=0.2 * batch)):
        m = t <= 30.0
        out = run_online(OnlineCalibrator(cfg), t[m], vl[m], vr[m], y[m])
        assert abs(out["b_eq"][-1] / batch - 1) < 0.03


def test_monitor_quiet_on_one_terrain_and_flags_a_change(protocol_run):
    t, vl, vr, y, _ = protocol_run
    cfg = prior_from_robot("husky")
    quiet = run_online(OnlineCalibrator(cfg), t, vl, vr, y)
    assert t[-1] - t[0] >= 590 and quiet["holds"].all()      # 10 minutes, no flag
    # a change of ground from chi 1.55 to 2.14 (issue 20: asphalt fit against ice data):
    # the yaw rate per side-speed difference drops by 1.55/2.14 from t = 400 s
    ys = np.where(t >= 400.0, y * 1.55 / 2.14, y)
    out = run_online(OnlineCalibrator(cfg), t, vl, vr, ys)
    after = out["t"] >= 400.0
    assert out["holds"][~after].all()
    turning = np.abs(vr - vl)[1:] >= cfg.dv_min
    first_turn = out["t"][after & turning][0]
    flagged = out["t"][after & ~out["holds"]]
    assert flagged.size and flagged[0] - first_turn < 10.0


def _borealtc_stream(terrain):
    from skidsteer.calibration.gyro import aligned_stream
    from skidsteer.calibration.logs import load_gyro_csv

    return aligned_stream(load_gyro_csv(DATA / f"borealtc_{terrain}_wheels.csv"))[:4]


def test_real_asphalt_to_ice_splice_is_flagged():
    a, b = _borealtc_stream("asphalt_00"), _borealtc_stream("ice_02")
    ta = a[0][-1] + (a[0][-1] - a[0][-2])
    t = np.r_[a[0], b[0] - b[0][0] + ta]
    vl, vr, y = (np.r_[a[i], b[i]] for i in (1, 2, 3))
    # prior and sigma_r from the asphalt run (BorealTC, 6.5 Hz): its batch b_eq and 0.8
    # of its RMS residual (tests/test_online.py documents this choice for 6.5-Hz streams)
    m = t < ta
    b_eq = float(np.sum((vr - vl)[m] ** 2) / np.sum((vr - vl)[m] * y[m]))
    sr = residual_sigma(vl[m], vr[m], y[m], b_eq)
    cfg = DEFAULT_ONLINE_CONFIG.replace(b_prior=b_eq, b_prior_sigma=0.02 * b_eq,
                                        sigma_r=0.8 * sr)
    out = run_online(OnlineCalibrator(cfg), t, vl, vr, y)
    after = out["t"] >= ta
    assert out["holds"][~after].all()                 # 52 s of asphalt: no flag
    flagged = out["t"][after & ~out["holds"]]
    assert flagged.size and flagged[0] - ta < 10.0    # flagged within 10 s on ice


def test_real_13_minutes_of_one_terrain_no_flag():
    # Husky deflated tile (DRIVE): 400 steady 2-s windows = 800 s of one terrain, fed as a
    # 0.5-Hz stream of window means with the gyro yaw rate and the lidar forward speed;
    # prior and sigma_r from the batch fit of the same windows
    from skidsteer.calibration.fits import fit_equivalent
    from skidsteer.calibration.logs import load_steady_csv

    w = load_steady_csv(DATA / "husky_deflated_tile_2023_12_12_16h16_steady.csv",
                        yaw_source="imu")
    fit = fit_equivalent(w)
    sr = residual_sigma(w.v_left, w.v_right, w.yaw_rate, fit.parameters["b_eq"])
    cfg = prior_from_fit(fit).replace(sigma_r=sr, sigma_v=0.1)
    t = 2.0 * np.arange(len(w))
    out = run_online(OnlineCalibrator(cfg), t, w.v_left, w.v_right, w.yaw_rate, w.v_x)
    assert out["holds"].all()
    assert abs(out["b_eq"][-1] / fit.parameters["b_eq"] - 1) < 0.03


def test_python_calibrator_equals_the_c_runtimes_reference():
    """ss.OnlineCalibrator against runtime/tests/adapt_ref.py, the reference the C runtime's
    ss_adapt_* is pinned to bit for bit (tests/test_runtime.py): the same seeded drives
    (skipped updates, NaN v_x, a change of ground, bad rows refused with the state kept), so
    Python and C agree to the last bit in double. Also: the C defaults are Python's."""
    import importlib.util
    from pathlib import Path

    from skidsteer.base.errors import InputError
    from skidsteer.calibration.online import DEFAULT_ONLINE_CONFIG, OnlineCalibrator, OnlineConfig

    path = Path(__file__).resolve().parents[1] / "runtime" / "tests" / "adapt_ref.py"
    spec = importlib.util.spec_from_file_location("adapt_ref", path)
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)
    base = ref.default_config()
    for f in ref.FIELDS:           # the C header's defaults (adapt_ref mirrors them) = Python's
        if f not in ("b_prior", "b_prior_sigma"):
            assert base[f] == getattr(DEFAULT_ONLINE_CONFIG, f), f
    refused = 0
    for name, cfg, rows in ref.cases():
        expect = ref.adapt_reference(cfg, rows)
        cal = OnlineCalibrator(OnlineConfig(**cfg))
        for row, want in zip(rows, expect):
            v_x = row[4] if rows.shape[1] == 5 else float("nan")
            if want[0] != 0:
                before = dataclasses.astuple(cal.state)
                with pytest.raises(InputError):
                    cal.update(*row[:4], v_x=v_x)
                assert dataclasses.astuple(cal.state) == before
                refused += 1
            else:
                cal.update(*row[:4], v_x=v_x)
            s = cal.state
            got = (s.k, s.P_k, s.g, s.P_g, s.m_r, s.m_v, s.t, s.n, cal.holds)
            assert got == tuple(float(x) if i < 8 else bool(x)
                                for i, x in enumerate(want[1:])), (name, row)
    # every bad row refused: 9 in each of four cases, 7 where there is no v_x column (its two
    # rows with an infinite v_x are then ordinary rows)
    assert refused == 9 * 4 + 7
