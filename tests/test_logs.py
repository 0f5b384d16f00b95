"""Recorded logs: steady-window CSVs, time-series CSVs, steady-window detection."""

import csv

import numpy as np
import pytest

from skidsteer.base.errors import InputError
from skidsteer.calibration.logs import (DATASETS, dataset_path, detect_format, load_log, load_steady_csv, load_timeseries_csv)
from skidsteer.calibration.windows import (SteadyWindows, TimeSeries, WindowOptions, body_twist_from_poses, detect_steady_windows)


def _file_rows(name):
    with open(dataset_path(name), newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


# ----- the shipped DRIVE tables ---------------------------------------------------------
@pytest.mark.parametrize("name, n", [("warthog_asphalt", 200), ("husky_deflated_tile", 400),
                                     ("warthog_sand", 200), ("husky_wetgrass", 81),
                                     ("warthog_asphalt_all", 300)])
def test_drive_tables_load_as_they_are(name, n):
    rows = _file_rows(name)             # reference: the CSV file itself, read by the csv module
    for w in (load_steady_csv(name), load_log(name), load_log(dataset_path(name))):
        assert len(w) == n == len(rows)
        for i in (0, 2, n // 2, n - 1):
            for col in ("v_left", "v_right", "v_x", "v_y", "yaw_rate"):
                assert getattr(w, col)[i] == float(rows[i][col])
        assert w.v_x_std is None and w.n_samples is None


def test_drive_first_rows_values():
    # data/husky_deflated_tile_steady.csv, row 1; data/warthog_asphalt_steady.csv, row 3.
    # Since issue 19: v = wheel speed x 0.1651 m (the URDF radius; before, 0.165 m) and
    # v_x, v_y, yaw_rate the lidar-pose slopes (DRIVE's v_x_pose ...); DRIVE's biased window
    # means (-0.310512, 0.0197914, 0.274052 before) are kept as v_x_icp, v_y_icp, yaw_rate_icp
    h = load_steady_csv("husky_deflated_tile")
    assert (h.v_left[0], h.v_right[0], h.v_x[0], h.v_y[0], h.yaw_rate[0]) == \
        (-0.391807, -0.171156, -0.26277, 0.020071, 0.221995)
    row = _file_rows("husky_deflated_tile")[0]
    assert (float(row["v_x_icp"]), float(row["yaw_rate_icp"])) == (-0.310512, 0.274052)
    w = load_steady_csv("warthog_asphalt")
    assert w.v_left[2] == 0.972846


def test_wheel_rad_s_columns_times_radius(tmp_path):
    # data/README.md: v = wheel angular speed x wheel radius (0.1651 m for the Husky, its URDF radius)
    rows = _file_rows("husky_deflated_tile")
    p = tmp_path / "rad.csv"
    p.write_text("wheel_left_rad_s,wheel_right_rad_s,v_x,v_y,yaw_rate\n" + "".join(
        f"{r['wheel_left_rad_s']},{r['wheel_right_rad_s']},{r['v_x']},{r['v_y']},"
        f"{r['yaw_rate']}\n" for r in rows))
    r = DATASETS["husky_deflated_tile"][1]
    w = load_log(p, wheel_radius=r)
    ref = load_steady_csv("husky_deflated_tile")
    np.testing.assert_allclose(w.v_left, ref.v_left, atol=2e-6)
    with pytest.raises(InputError, match="wheel_radius"):
        load_log(p)


def test_steady_windows_csv_round_trip_with_optional_columns(tmp_path):
    w = SteadyWindows([0.1, 0.2], [0.3, 0.4], [0.2, 0.3], [0.0, 0.01], [0.5, 0.25],
                      v_x_std=[0.01, 0.02], n_samples=[50, 60], t_start=[0, 5], t_end=[2, 7])
    w.to_csv(tmp_path / "w.csv")
    back = load_steady_csv(tmp_path / "w.csv")
    for k in ("v_left", "v_right", "v_x", "v_y", "yaw_rate", "v_x_std", "n_samples",
              "t_start", "t_end"):
        np.testing.assert_array_equal(getattr(back, k), getattr(w, k))
    assert back.v_y_std is None
    sub = back.subset(np.array([False, True]))
    assert sub.n_samples.tolist() == [60] and sub.t_end.tolist() == [7]
    assert detect_format(tmp_path / "w.csv") == "steady-csv"


def test_steady_windows_reject_bad_optional_column():
    with pytest.raises(InputError, match="v_x_std"):
        SteadyWindows([0.1], [0.1], [0.1], [0.0], [0.0], v_x_std=[-1.0])
    with pytest.raises(InputError, match="n_samples"):
        SteadyWindows([0.1], [0.1], [0.1], [0.0], [0.0], n_samples=[1, 2])


# ----- steady-window detection ----------------------------------------------------------
LEVELS = [(0.0, 5.0, 0.30, 0.30), (5.0, 10.0, -0.20, 0.20), (10.0, 15.0, 0.40, 0.10),
          (15.0, 20.0, 0.00, 0.00)]


def _piecewise(dt=0.02, noise=0.01, seed=1, b_eq=0.8):
    """Side speeds held at LEVELS; twist of an equivalent drive of track b_eq (eq. 3.2)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 20.0, dt)
    vl, vr = np.zeros_like(t), np.zeros_like(t)
    for t0, t1, a, b in LEVELS:
        on = (t >= t0) & (t < t1)
        vl[on], vr[on] = a, b
    vx, vy, r = (vl + vr) / 2, 0 * t, (vr - vl) / b_eq
    sig = [noise * rng.standard_normal(t.size) for _ in range(5)]
    return t, vl + sig[0], vr + sig[1], vx + sig[2], vy + sig[3], r + sig[4], (vl, vr)


def test_detects_each_level_once():
    t, vl, vr, vx, vy, r, _ = _piecewise()
    w = detect_steady_windows(t, vl, vr, vx, vy, r)
    assert len(w) == 4
    for k, (t0, t1, a, b) in enumerate(LEVELS):
        # means of 250 samples of N(0, 0.01): 5 sigma = 0.0032
        assert abs(w.v_left[k] - a) < 0.0032 and abs(w.v_right[k] - b) < 0.0032
        assert abs(w.yaw_rate[k] - (b - a) / 0.8) < 0.0032
        assert w.t_start[k] == pytest.approx(t0, abs=0.03)
        assert w.t_end[k] == pytest.approx(t1 - 0.02, abs=0.03)
        assert w.n_samples[k] == pytest.approx(250, abs=2)
        assert 0.007 < w.v_x_std[k] < 0.013                 # the noise, 0.01


def test_settle_drops_the_start_of_each_window():
    t, vl, vr, vx, vy, r, _ = _piecewise()
    w = detect_steady_windows(t, vl, vr, vx, vy, r, settle=1.5)
    assert len(w) == 4
    np.testing.assert_allclose(w.t_start, [t0 + 1.5 for t0, *_ in LEVELS], atol=0.03)


def test_gap_splits_a_window():
    t, vl, vr, vx, vy, r, _ = _piecewise()
    keep = (t < 2.0) | (t > 3.0)                            # a 1 s hole in the first level
    w = detect_steady_windows(t[keep], vl[keep], vr[keep], vx[keep], vy[keep], r[keep])
    assert len(w) == 5
    assert w.t_end[0] == pytest.approx(1.98, abs=1e-9) and w.t_start[1] > 3.0
    w = detect_steady_windows(t[keep], vl[keep], vr[keep], vx[keep], vy[keep], r[keep],
                              max_gap=2.0)
    assert len(w) == 4


def test_a_slow_ramp_is_cut_into_steady_pieces():
    t = np.arange(0.0, 10.0, 0.01)
    ramp = 0.05 * t                                          # 0.05 m/s per s
    z = np.zeros_like(t)
    w = detect_steady_windows(t, ramp, ramp, ramp, z, z, window=1.0, max_std=0.05)
    assert len(w) >= 4
    # each piece: span >= window, and steady: std and half-mean difference <= 0.05 m/s;
    # for a ramp of slope s over L seconds the half means differ by s L / 2 (<= 0.05: L <= 2)
    spans = w.t_end - w.t_start
    assert np.all(spans >= 1.0 - 1e-9) and np.all(spans <= 2.0 + 0.01)
    assert np.all(w.v_left_std <= 0.05)
    assert np.all(w.t_start[1:] > w.t_end[:-1])             # disjoint, in time order
    np.testing.assert_allclose(w.v_left, 0.05 * (w.t_start + w.t_end) / 2, atol=1e-9)


def test_no_steady_window_names_the_threshold():
    t, vl, vr, vx, vy, r, _ = _piecewise(noise=0.01)
    rng = np.random.default_rng(5)
    noisy = vx + 0.2 * rng.standard_normal(t.size)
    with pytest.raises(InputError, match=r"v_x, over max_std = 0.05 m/s; relax max_std"):
        detect_steady_windows(t, vl, vr, noisy, vy, r)
    w = detect_steady_windows(t, vl, vr, noisy, vy, r, max_std=0.3)
    assert len(w) == 4
    with pytest.raises(InputError, match="max_std_yaw"):
        detect_steady_windows(t, vl, vr, vx, vy, r + 0.3 * rng.standard_normal(t.size))
    # the smoothed test finds the windows; the means still use the raw samples
    w = detect_steady_windows(t, vl, vr, noisy, vy, r, smooth=0.5, window=2.0)
    assert len(w) == 4 and np.all(w.v_x_std > 0.15)


def test_too_few_samples_and_short_logs():
    t = np.arange(5) * 0.1
    z = np.zeros(5)
    with pytest.raises(InputError, match="too few samples"):
        detect_steady_windows(t, z, z, z, z, z)
    t = np.arange(20) * 0.01
    z = np.zeros(20)
    with pytest.raises(InputError, match="lower window or min_samples"):
        detect_steady_windows(t, z, z, z, z, z, window=1.0)


def test_detection_rejects_bad_options_and_data():
    t, vl, vr, vx, vy, r, _ = _piecewise()
    with pytest.raises(InputError, match="window"):
        detect_steady_windows(t, vl, vr, vx, vy, r, window=-1)
    with pytest.raises(InputError, match="min_samples"):
        detect_steady_windows(t, vl, vr, vx, vy, r, min_samples=1.5)
    with pytest.raises(InputError, match="strictly increasing"):
        detect_steady_windows(t[::-1], vl, vr, vx, vy, r)
    bad = vx.copy()
    bad[7] = np.nan
    with pytest.raises(InputError, match="sample 7"):
        detect_steady_windows(t, vl, vr, bad, vy, r)


def test_window_options_are_the_keywords_in_one_object():
    t, vl, vr, vx, vy, r, _ = _piecewise()
    keep = (t < 2.0) | (t > 3.0)                            # a 1 s hole in the first level
    cols = [a[keep] for a in (t, vl, vr, vx, vy, r)]
    opts = WindowOptions(max_gap=2.0, settle=1.5)
    by_opts = detect_steady_windows(*cols, options=opts)
    by_kw = detect_steady_windows(*cols, max_gap=2.0, settle=1.5)
    # the 1 s hole is bridged (max_gap 2 s): the four levels, each 1.5 s late (settle)
    assert len(by_opts) == 4
    np.testing.assert_array_equal(by_opts.t_start, by_kw.t_start)
    np.testing.assert_allclose(by_opts.t_start, [t0 + 1.5 for t0, *_ in LEVELS], atol=0.03)
    # a keyword replaces that field of the options: max_gap 0.5 s splits the first level
    assert len(detect_steady_windows(*cols, options=opts, max_gap=0.5)) == 5
    assert WindowOptions.of(opts, window=2.0) == WindowOptions(window=2.0, max_gap=2.0,
                                                               settle=1.5)
    assert WindowOptions(max_std=0.03).wheel_threshold == 0.03     # max_std_wheel unset
    assert WindowOptions(max_std=0.03, max_std_wheel=0.1).wheel_threshold == 0.1


@pytest.mark.parametrize("field, value, rule", [
    ("window", 0.0, "window: must be > 0"), ("max_std", -1.0, "max_std: must be > 0"),
    ("max_std_wheel", 0.0, "max_std_wheel: must be > 0"),
    ("settle", -0.1, "settle: must be >= 0"), ("smooth", float("nan"), "smooth: must be"),
    ("min_samples", 1, "min_samples: must be a whole number >= 2"),
])
def test_window_options_refuse_bad_values(field, value, rule):
    with pytest.raises(InputError) as exc:
        WindowOptions(**{field: value})
    assert exc.value.field == field and str(exc.value).startswith(rule)


def test_load_log_takes_window_options(tmp_path):
    t, vl, vr, vx, vy, r, _ = _piecewise()
    path = tmp_path / "run.csv"
    TimeSeries(t, vl, vr, vx, vy, r).to_csv(path)
    w = load_log(path, options=WindowOptions(settle=1.5))
    np.testing.assert_allclose(w.t_start, [t0 + 1.5 for t0, *_ in LEVELS], atol=0.03)
    with pytest.raises(InputError, match="options: must be a WindowOptions"):
        load_log(path, options={"settle": 1.5})


# ----- poses and time-series CSVs -------------------------------------------------------
def test_body_twist_of_a_circle():
    # closed form: x = R sin(w t), y = R (1 - cos(w t)), yaw = w t  ->  v_x = R w, v_y = 0
    R, om = 2.0, 0.7
    t = np.linspace(0, 30, 3001)
    yaw = np.angle(np.exp(1j * om * t))                     # wrapped to (-pi, pi]
    vx, vy, r = body_twist_from_poses(t, R * np.sin(om * t), R * (1 - np.cos(om * t)), yaw)
    np.testing.assert_allclose(r, om, atol=1e-9)
    np.testing.assert_allclose(vx, R * om, rtol=1e-4)
    np.testing.assert_allclose(vy, 0.0, atol=1e-4)


def test_timeseries_csv_round_trip(tmp_path):
    t, vl, vr, vx, vy, r, _ = _piecewise()
    ts = TimeSeries(t, vl, vr, vx, vy, r)
    ts.to_csv(tmp_path / "ts.csv")
    back = load_timeseries_csv(tmp_path / "ts.csv")
    for k in ("t", "v_left", "v_right", "v_x", "v_y", "yaw_rate"):
        np.testing.assert_allclose(getattr(back, k), getattr(ts, k), rtol=1e-9, atol=1e-12)
    assert detect_format(tmp_path / "ts.csv") == "timeseries-csv"
    a = load_log(tmp_path / "ts.csv")
    b = ts.steady_windows()
    np.testing.assert_allclose(a.v_x, b.v_x, rtol=1e-8)


@pytest.fixture(scope="module")
def utar_run():
    from skidsteer.model.inputs import Schedule
    from skidsteer.kinematic.models import simulate_model

    times, v1, v2 = [0, 3, 6, 9], [0.3, -0.2, 0.4, 0.0], [0.3, 0.2, 0.1, 0.0]
    return simulate_model("utar", Schedule(times, v1, v2), 12.0, sample_dt=0.02), v1, v2


def test_timeseries_csv_with_poses_and_wheel_rad_s(tmp_path, utar_run):
    """Dynamic-model run written as poses and wheel rad/s; windows = steady states."""
    from skidsteer.solve.steady import solve_steady_state

    tr, v1, v2 = utar_run
    radius = 0.125
    lines = ["# a comment line, skipped", "t,wheel_left_rad_s,wheel_right_rad_s,x,y,yaw"]
    rows = zip(tr.t, tr.v1 / radius, tr.v2 / radius, tr.x, tr.y, np.angle(np.exp(1j * tr.yaw)))
    lines += [",".join(repr(float(v)) for v in row) for row in rows]
    p = tmp_path / "poses.csv"
    p.write_text("\n".join(lines) + "\n")
    w = load_log(p, wheel_radius=radius, settle=1.0)
    st = solve_steady_state("utar", np.array(v1), np.array(v2))     # eq. 3.1
    assert len(w) == 4
    np.testing.assert_allclose(w.v_left, v1, atol=1e-12)
    np.testing.assert_allclose(w.v_right, v2, atol=1e-12)
    np.testing.assert_allclose(w.yaw_rate, st.yaw_rate, atol=1e-6)
    np.testing.assert_allclose(w.v_x, st.V_F, atol=1e-4)            # central differences
    np.testing.assert_allclose(w.v_y, st.V_S, atol=1e-4)
    with pytest.raises(InputError, match="wheel_radius"):
        load_log(p)


def test_timeseries_csv_errors(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("t,v_left,v_right,v_x\n0,0,0,0\n")
    with pytest.raises(InputError, match=r"a body twist \(v_x, v_y, yaw_rate\), a pose \(x, y, yaw\) or a gyro"):
        load_log(p)
    p.write_text("t,v_left,v_right,v_x,v_y,yaw_rate\n0,0,0,0,0,0\n0,0,0,0,0,zero\n")
    with pytest.raises(InputError, match="yaw_rate: has a value that is not a number"):
        load_log(p)
    p.write_text("t,v_left,v_right,v_x,v_y,yaw_rate\n1,0,0,0,0,0\n0,0,0,0,0,0\n")
    with pytest.raises(InputError, match="strictly increasing"):
        load_log(p)
    with pytest.raises(InputError, match="file not found"):
        load_log(tmp_path / "none.csv")
    with pytest.raises(InputError, match="not a ROS 2 bag"):
        load_log(tmp_path)
    with pytest.raises(InputError, match="did you mean 'rosbag2'"):
        load_log(p, format="rosbag")
    with pytest.raises(InputError, match="not a time series"):
        from skidsteer.calibration.logs import load_timeseries
        load_timeseries("warthog_asphalt")
