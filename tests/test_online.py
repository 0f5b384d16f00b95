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
                                          OnlineConfig, current_reference, prior_from_fit,
                                          prior_from_robot, residual_sigma, run_online)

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
        nan = float("nan")
        for row, want in zip(rows, expect):
            v_x = row[4] if rows.shape[1] >= 5 else nan
            il, ir = (row[5], row[6]) if rows.shape[1] == 7 else (nan, nan)
            if want[0] != 0:
                before = dataclasses.astuple(cal.state)
                with pytest.raises(InputError):
                    cal.update(*row[:4], v_x=v_x, i_left=il, i_right=ir)
                assert dataclasses.astuple(cal.state) == before
                refused += 1
            else:
                cal.update(*row[:4], v_x=v_x, i_left=il, i_right=ir)
            s = cal.state
            flags = sum(1 << i for i, m in enumerate(("yaw response", "forward speed",
                                                      "turning resistance"))
                        if m in cal.flagged)
            got = (s.k, s.P_k, s.g, s.P_g, s.m_r, s.m_v, s.t, s.n, cal.holds, s.c_i,
                   s.dv_hold, s.t_hold, flags)
            assert got == tuple(bool(x) if i == 8 else int(x) if i == 12 else float(x)
                                for i, x in enumerate(want[1:])), (name, row)
    # every bad row refused: 11 in each of the five cases with currents (two of them an
    # infinite current), 9 in the one without currents, 7 in the one without v_x either
    # (their rows with an infinite v_x or current are then ordinary rows)
    assert refused == 11 * 5 + 9 + 7


# ----- the turning-resistance monitor (motor currents) -------------------------------------
def test_current_monitor_follows_the_specification():
    # spec steps 1 and 2 (module docstring), evaluated by hand over three updates
    cfg = DEFAULT_ONLINE_CONFIG.replace(current_base=4.0, current_per_dv=50.0,
                                        steady_tol=0.05, steady_time=0.2)
    cal = OnlineCalibrator(cfg)
    assert cal.state.dv_hold == 0.0 and cal.state.t_hold == 0.0 and cal.c_i == 0.0
    cal.update(0.1, 0.3, 0.25, 0.15, i_left=3.0, i_right=-4.0)   # dv 0.2 moved: t_hold 0
    assert cal.state.dv_hold == pytest.approx(0.2) and cal.state.t_hold == 0.0
    assert cal.c_i == 0.0                                      # not steady long enough yet
    cal.update(0.1, 0.32, 0.25, 0.15, i_left=3.0, i_right=-4.0)  # within 0.05: t_hold 0.15
    assert cal.state.t_hold == pytest.approx(0.15) and cal.c_i == 0.0
    cal.update(0.1, 0.32, 0.25, 0.15, i_left=3.0, i_right=-4.0)  # t_hold 0.3 >= 0.2: gated
    x = (3.0 + 4.0 - 4.0) / (50.0 * 0.22)                      # magnitudes of the currents
    assert cal.c_i == pytest.approx(0.15 * (0.5 - x), rel=1e-12)
    assert cal.holds and cal.flagged == ()
    # a gyro turning slower than current_yaw_min, or no currents: c_i unchanged
    c0 = cal.c_i
    cal.update(0.1, 0.32, 0.01, 0.15, i_left=0.0, i_right=0.0)
    cal.update(0.1, 0.32, 0.25, 0.15)
    assert cal.c_i == c0
    # x clipped at 0 (no turning current at all): c_i grows by drift * dt
    cal.update(0.1, 0.32, 0.25, 0.15, i_left=1.0, i_right=1.0)
    assert cal.c_i == pytest.approx(c0 + 0.15 * 0.5, rel=1e-12)
    for _ in range(30):
        cal.update(0.1, 0.32, 0.25, 0.15, i_left=1.0, i_right=1.0)
    assert not cal.holds and cal.flagged == ("turning resistance",)


def test_current_inputs_and_settings_refused():
    cal = OnlineCalibrator(current_base=4.0, current_per_dv=50.0)
    before = dataclasses.astuple(cal.state)
    for kw in ({"i_left": math.inf}, {"i_right": -math.inf}):
        with pytest.raises(InputError, match="i_"):
            cal.update(0.1, 0.3, 0.2, 0.01, **kw)
    assert dataclasses.astuple(cal.state) == before
    for kw, field in (({"current_per_dv": -1.0}, "current_per_dv"),
                      ({"current_drift": 1.0}, "current_drift"),
                      ({"current_threshold": 0.0}, "current_threshold"),
                      ({"steady_time": math.nan}, "steady_time")):
        with pytest.raises(InputError, match=field):
            OnlineConfig(**kw)
    with pytest.raises(InputError, match="straight"):
        current_reference(np.full(50, 0.1), np.full(50, 0.3), np.full(50, 0.3),
                          np.full(50, 5.0), np.full(50, 5.0))


def _borealtc_currents(terrain):
    import csv

    t, vl, vr, y = _borealtc_stream(terrain)
    with open(DATA / f"borealtc_{terrain}_wheels.csv") as f:
        rows = list(csv.DictReader(f))
    tw = np.array([float(r["t"]) for r in rows])
    idx = np.searchsorted(tw, t)
    assert np.allclose(tw[idx], t)                       # the encoder rows aligned_stream kept
    il = np.array([float(rows[i]["current_left_A"]) for i in idx])
    ir = np.array([float(rows[i]["current_right_A"]) for i in idx])
    return t, vl, vr, y, il, ir


def test_real_splice_flagged_by_the_turning_resistance():
    # BorealTC (Husky, 6.5 Hz): asphalt then ice. The yaw response hardly changes (b_eq 0.836
    # against 0.844 m), the turning current about tenfold: the reference of the asphalt run
    # (all of it, or its first 25 s) flags the ice within 10 s (issue 20's goal) through the
    # turning-resistance monitor, and nothing on the asphalt
    a, b = _borealtc_currents("asphalt_00"), _borealtc_currents("ice_02")
    ta = a[0][-1] + (a[0][-1] - a[0][-2])
    t = np.r_[a[0], b[0] - b[0][0] + ta]
    vl, vr, y, il, ir = (np.r_[a[i], b[i]] for i in range(1, 6))
    m = t < ta
    b_eq = float(np.sum((vr - vl)[m] ** 2) / np.sum((vr - vl)[m] * y[m]))
    sr = residual_sigma(vl[m], vr[m], y[m], b_eq)   # the full residual: the gyro monitor is quiet
    base = DEFAULT_ONLINE_CONFIG.replace(b_prior=b_eq, b_prior_sigma=0.02 * b_eq, sigma_r=sr)
    for ref in (m, t < 25.0):
        cfg = current_reference(vl[ref], vr[ref], y[ref], il[ref], ir[ref], config=base)
        assert 80 < cfg.current_per_dv < 130 and 5 < cfg.current_base < 6   # A/(m/s), A
        out = run_online(OnlineCalibrator(cfg), t, vl, vr, y, i_left=il, i_right=ir)
        after = out["t"] >= ta
        assert out["holds"][~after].all()
        assert out["c_i"][~after].max() < 0.25 * cfg.current_threshold
        flagged = out["t"][after & out["turning"]]
        assert flagged.size and flagged[0] - ta < 10.0
        assert not out["holds"][np.searchsorted(out["t"], flagged[0])]
    # the ice run's own reference: ice draws no turning current (median 0 A/(m/s)), so
    # there is none to lose; the reference says so instead of arming a monitor
    with pytest.raises(InputError, match="no turning current"):
        current_reference(*b[1:])
    # the current monitor alone keeps quiet on the ice run with the asphalt reference off
    out = run_online(OnlineCalibrator(base), t, vl, vr, y, i_left=il, i_right=ir)
    assert out["c_i"].max() == 0.0


def test_real_wet_grass_646_s_no_turning_flag():
    # Husky on wet grass (doughnut_calib raw log, 646 s, one terrain): currents at each of
    # their changes (6.7 Hz), wheel speeds held between their slow updates. No gyro: the
    # yaw rate fed is (v_r - v_l)/b with the run's own b (0.53846 m, its config). Fed as
    # recorded (held speeds) and at the fresh wheel updates only; reference from the whole
    # run and from its first half: never flagged
    d = np.genfromtxt(DATA / "husky_wetgrass_currents.csv", delimiter=",", names=True)
    r = 0.15875                                   # m, the run's wheel radius (its config)
    vl_all, vr_all = d["wheel_left_rad_s"] * r, d["wheel_right_rad_s"] * r
    fresh = np.r_[0, np.flatnonzero((np.diff(vl_all) != 0) | (np.diff(vr_all) != 0)) + 1]
    for idx in (np.arange(d.size), fresh):
        t, vl, vr = d["t"][idx], vl_all[idx], vr_all[idx]
        il, ir = d["current_left_A"][idx], d["current_right_A"][idx]
        y = (vr - vl) / 0.53846
        assert t[-1] - t[0] > 600
        for ref in (t >= 0, t < t[-1] / 2):
            cfg = current_reference(vl[ref], vr[ref], y[ref], il[ref], ir[ref])
            out = run_online(OnlineCalibrator(cfg), t, vl, vr, y, i_left=il, i_right=ir)
            assert not out["turning"].any()
            assert out["c_i"].max() < 0.9 * cfg.current_threshold


def _simulated_currents(terrain, duration, seed):
    """A protocol on the dynamic model (MODEL.md section 2) on ``terrain``, with seeded
    encoder (0.01 m/s) and gyro (0.02 rad/s) noise, and a current proxy per side: the
    motoring part of the side's longitudinal contact force times the wheel radius over a
    torque constant (3.5 N m/A, so that a turn on asphalt draws about 10 A), plus 2 A of
    electronics and 0.5 A of noise; braking reads 0 A, as the Husky's drivers do."""
    from skidsteer.calibration.protocol import make_protocol, motor_lag
    from skidsteer.model.chassis import LEFT, RIGHT
    from skidsteer.model.dynamics import contact_state
    from skidsteer.model.inputs import Schedule
    from skidsteer.model.robot import Robot
    from skidsteer.model.terrain import apply_terrain
    from skidsteer.solve.simulate import simulate_batch

    rob = apply_terrain(Robot.load("husky"), terrain)
    p = make_protocol("husky", duration=duration, seed=5)
    tt = np.arange(0.0, p.total, 0.02)
    cl, cr = p.command_at(tt)
    sl, sr = motor_lag(cl, cr, 0.02, 0.15)             # motor lag 0.15 s
    tr = simulate_batch(rob, Schedule(tt, sl, sr), float(tt[-1]), sample_dt=0.05,
                        method="rk4")
    assert tr.success
    ch = rob.chassis()
    F = contact_state(ch, tr.V_F, tr.V_S, tr.yaw_rate, tr.v1, tr.v2).F
    side = np.asarray(ch.side)
    rng = np.random.default_rng(seed)
    n = tr.t.size
    cur = [np.maximum(0.0, F[:, side == s].sum(axis=1) * np.sign(v)) * 0.165 / 3.5 + 2.0
           + 0.5 * rng.standard_normal(n) for s, v in ((LEFT, tr.v1), (RIGHT, tr.v2))]
    return (tr.t, tr.v1 + 0.01 * rng.standard_normal(n), tr.v2 + 0.01 * rng.standard_normal(n),
            tr.yaw_rate + 0.02 * rng.standard_normal(n), cur[0], cur[1])


def test_simulated_10_minutes_quiet_and_a_friction_change_flagged():
    # the Husky on asphalt for 10 minutes (reference: its first 2 minutes) never flags; the
    # same run continued on ice (friction 1.02/1.28 -> 0.07, the shipped terrains) from
    # 400 s is flagged within 10 s of the change
    A = _simulated_currents("asphalt", 600, 1)
    I = _simulated_currents("ice", 600, 2)
    assert A[0][-1] >= 590
    m = A[0] <= 120
    cfg = current_reference(*(x[m] for x in A[1:]))
    out = run_online(OnlineCalibrator(cfg), A[0], A[1], A[2], A[3], i_left=A[4], i_right=A[5])
    assert not out["turning"].any() and out["c_i"].max() < 0.5 * cfg.current_threshold
    sp = A[0] >= 400
    S = [np.where(sp, I[i], A[i]) for i in range(6)]
    out = run_online(OnlineCalibrator(cfg), S[0], S[1], S[2], S[3], i_left=S[4], i_right=S[5])
    after = out["t"] >= 400
    assert not out["turning"][~after].any()
    flagged = out["t"][after & out["turning"]]
    assert flagged.size and flagged[0] - 400 < 10.0


def test_c_defaults_and_their_comment_are_python_s():
    # reference: ss.DEFAULT_ONLINE_CONFIG (doc/calibration.md's table of defaults); the
    # header's ss_adapt_config_default() and the comment above its declaration say the same
    import re

    header = (Path(__file__).resolve().parents[1] / "src" / "skidsteer" / "runtime_c" /
              "skidsteer.h").read_text()
    body = header[header.index("SSDEF ss_adapt_config ss_adapt_config_default(void)\n{"):]
    body = body[:body.index("return c;")]
    code = {k: float(v) for k, v in
            re.findall(r"c\.(\w+) = (?:SS__R\()?([-+0-9.e]+)\)?;", body)}
    decl = header.index("SSDEF ss_adapt_config ss_adapt_config_default(void);")
    comment = header[header.rindex("/*", 0, decl):decl]
    said = {k: float(v) for k, v in re.findall(r"\b([a-z_]+) ([-+0-9.]+(?:e-?\d+)?)\b",
                                                   comment)}
    fields = {f.name for f in dataclasses.fields(DEFAULT_ONLINE_CONFIG)} - {
        "b_prior", "b_prior_sigma"}          # NaN in C: the caller must set them
    assert fields <= set(code), fields - set(code)
    for name in fields:
        want = float(getattr(DEFAULT_ONLINE_CONFIG, name))
        assert code[name] == pytest.approx(want, rel=1e-12), name
        assert said.get(name) == pytest.approx(want, rel=1e-12), (name, said.get(name))
