"""ROS 1 and ROS 2 bags written with rosbags, read back with load_log."""

import numpy as np
import pytest

# rosbags is needed to write the bags (write_bag) and to read them; the joint-name helpers
# (test_joint_guessing_and_parsing) run without it, so the skip is per test, not per module
from skidsteer.calibration.bags import guess_wheel_joints, parse_joint_list, read_bag
from skidsteer.base.errors import InputError
from skidsteer.calibration.logs import load_log, load_timeseries

RADIUS = 0.1651                         # Husky wheel radius, m (presets.PRESET_WHEEL_RADIUS)
TIMES = [0.0, 3.0, 6.0, 9.0, 12.0]
V1 = [0.3, -0.2, 0.4, 0.1, 0.0]
V2 = [0.3, 0.2, 0.1, 0.5, 0.0]
HUSKY_LEFT = ("front_left_wheel_joint", "rear_left_wheel_joint")
HUSKY_RIGHT = ("front_right_wheel_joint", "rear_right_wheel_joint")


@pytest.fixture(scope="module")
def run():
    """The Husky preset's dynamic model from rest through five held side-speed pairs."""
    from skidsteer.model.inputs import Schedule
    from skidsteer.kinematic.models import simulate_model

    return simulate_model("husky", Schedule(TIMES, V1, V2), 15.0, sample_dt=0.02)


@pytest.fixture(scope="module")
def truth():
    """Steady states at the five pairs (eq. 3.1): what the windows must recover."""
    from skidsteer.solve.steady import solve_steady_state

    return solve_steady_state("husky", np.array(V1), np.array(V2)).check()


def write_bag(path, tr, *, ros1=False, storage="sqlite3", gt="odom", twist=True,
              left=HUSKY_LEFT, right=HUSKY_RIGHT, extra=("arm_joint",), signs=None,
              gt_every=2, noise=0.0, seed=0, zero_stamps=False, topics=None,
              extra_topics=(), t_offset=1000.0):
    """Write JointState (wheel rad/s) and ground truth (Odometry or PoseStamped) of a run."""
    pytest.importorskip("rosbags")
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    T = ts.types
    rng = np.random.default_rng(seed)
    wheel_topic, gt_topic = topics or ("/joint_states", "/ground_truth")

    def stamp(t):
        ns = 0 if zero_stamps else int(round((t_offset + t) * 1e9))
        return T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)

    def header(t, frame):
        H = T["std_msgs/msg/Header"]
        return H(seq=0, stamp=stamp(t), frame_id=frame) if ros1 else \
            H(stamp=stamp(t), frame_id=frame)

    ser = ts.serialize_ros1 if ros1 else ts.serialize_cdr
    if ros1:
        from rosbags.rosbag1 import Writer
        writer = Writer(path)
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer
        writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP if storage == "mcap"
                        else StoragePlugin.SQLITE3)
    JS = T["sensor_msgs/msg/JointState"]
    gtype = {"odom": "nav_msgs/msg/Odometry", "pose": "geometry_msgs/msg/PoseStamped"}[gt]
    names = list(left) + list(right) + list(extra)
    sign = np.ones(len(left) + len(right)) if signs is None else np.asarray(signs, float)
    V3, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
    with writer:
        cj = writer.add_connection(wheel_topic, JS.__msgtype__, typestore=ts)
        cg = writer.add_connection(gt_topic, gtype, typestore=ts)
        others = [writer.add_connection(tp, ty, typestore=ts) for tp, ty in extra_topics]
        for k, t in enumerate(tr.t):
            bag_ns = int(round((t_offset + t) * 1e9)) + 1000
            w = np.r_[np.full(len(left), tr.v1[k]), np.full(len(right), tr.v2[k])] / RADIUS
            w = sign * (w + noise * rng.standard_normal(w.size))
            msg = JS(header=header(t, ""), name=names, position=np.zeros(len(names)),
                     velocity=np.r_[w, np.zeros(len(extra))], effort=np.zeros(0))
            writer.write(cj, bag_ns, ser(msg, JS.__msgtype__))
            if k % gt_every:
                continue
            pose = T["geometry_msgs/msg/Pose"](
                position=T["geometry_msgs/msg/Point"](x=float(tr.x[k]), y=float(tr.y[k]), z=0.0),
                orientation=Q(x=0.0, y=0.0, z=float(np.sin(tr.yaw[k] / 2)),
                              w=float(np.cos(tr.yaw[k] / 2))))
            if gt == "odom":
                on = 1.0 if twist else 0.0
                tw = T["geometry_msgs/msg/Twist"](
                    linear=V3(x=on * float(tr.V_F[k]), y=on * float(tr.V_S[k]), z=0.0),
                    angular=V3(x=0.0, y=0.0, z=on * float(tr.yaw_rate[k])))
                msg = T["nav_msgs/msg/Odometry"](
                    header=header(t, "odom"), child_frame_id="base_link",
                    pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose,
                                                                   covariance=np.zeros(36)),
                    twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=tw,
                                                                     covariance=np.zeros(36)))
            else:
                msg = T["geometry_msgs/msg/PoseStamped"](header=header(t, "map"), pose=pose)
            writer.write(cg, bag_ns, ser(msg, gtype))
            for c in others:
                writer.write(c, bag_ns, ser(msg, gtype))
    return path


def check_windows(w, truth, *, twist_tol, wheel_tol=1e-9):
    assert len(w) == 5
    np.testing.assert_allclose(w.v_left, V1, atol=wheel_tol)
    np.testing.assert_allclose(w.v_right, V2, atol=wheel_tol)
    np.testing.assert_allclose(w.v_x, truth.V_F, atol=twist_tol)
    np.testing.assert_allclose(w.v_y, truth.V_S, atol=twist_tol)
    np.testing.assert_allclose(w.yaw_rate, truth.yaw_rate, atol=twist_tol)
    # each window lies inside its held segment, after the settle time
    for k, t0 in enumerate(TIMES):
        assert t0 + 1.0 <= w.t_start[k] + 1e-6 and w.t_end[k] <= t0 + 3.0 + 1e-6


def test_ros2_sqlite_odometry_twist(tmp_path, run, truth):
    bag = write_bag(tmp_path / "run", run)
    w = load_log(bag, wheel_radius=RADIUS, settle=1.0)
    check_windows(w, truth, twist_tol=1e-6)          # the twist is the model's own
    ts = load_timeseries(bag, wheel_radius=RADIUS)
    assert ts.info["format"] == "rosbag2" and ts.info["ground_truth"] == "twist"
    assert ts.info["left_joints"] == list(HUSKY_LEFT) and ts.info["odom_topic"] == \
        "/ground_truth"
    assert ts.info["t0"] == pytest.approx(1000.0)    # header stamps, not bag time
    # ground truth at 25 Hz over 15 s: 376 stamps
    assert len(ts) == 376


def test_ros1_posestamped_differentiated(tmp_path, run, truth):
    bag = write_bag(tmp_path / "run.bag", run, ros1=True, gt="pose")
    w = load_log(bag, wheel_radius=RADIUS, settle=1.0)
    # central differences of poses 0.04 s apart: error of order (yaw rate dt)^2 v / 6
    check_windows(w, truth, twist_tol=1e-4)
    assert load_timeseries(bag, wheel_radius=RADIUS).info["format"] == "rosbag1"


def test_ros2_mcap_zero_twist_uses_the_pose(tmp_path, run, truth):
    bag = write_bag(tmp_path / "run", run, storage="mcap", twist=False)
    for path in (bag, bag / "run.mcap"):
        ts = load_timeseries(path, wheel_radius=RADIUS)
        assert ts.info["ground_truth"] == "pose (differentiated)"
        check_windows(ts.steady_windows(settle=1.0), truth, twist_tol=1e-4)
    with pytest.raises(InputError, match="'twist' needs a nav_msgs/Odometry"):
        write_bag(tmp_path / "p", run, gt="pose")
        load_log(tmp_path / "p", wheel_radius=RADIUS, odom_source="twist")


def test_ros2_db3_file_and_zero_header_stamps(tmp_path, run, truth):
    bag = write_bag(tmp_path / "run", run, zero_stamps=True)
    ts = load_timeseries(bag / "run.db3", wheel_radius=RADIUS)
    assert ts.info["t0"] == pytest.approx(1000.0 + 1e-6)      # bag time (stamp + 1 us)
    check_windows(ts.steady_windows(settle=1.0), truth, twist_tol=1e-6)


def test_noisy_wheels_guessed_warthog_names_and_a_flipped_joint(tmp_path, run, truth):
    left, right = ("fl_wheel_jnt", "bl_wheel_jnt"), ("fr_wheel_jnt", "br_wheel_jnt")
    # the rear right joint is mounted the other way: its velocity is negated
    bag = write_bag(tmp_path / "run", run, left=left, right=right, noise=0.05, seed=3,
                    signs=[1, 1, 1, -1])
    wrong = load_log(bag, wheel_radius=RADIUS, settle=1.0)
    np.testing.assert_allclose(wrong.v_right, 0.0, atol=0.003)   # the pair cancels out
    w = load_log(bag, wheel_radius=RADIUS, settle=1.0, right_joints="fr_wheel_jnt,-br_wheel_jnt")
    # 100 samples of 0.05 rad/s noise, 2 wheels, x 0.1651 m: sigma 0.0006 m/s; 5 sigma
    check_windows(w, truth, twist_tol=1e-6, wheel_tol=0.003)
    assert w.v_left_std.max() < 0.01


def test_joint_guessing_and_parsing():
    names = ["front_left_wheel", "rear_left_wheel_joint", "front_right_wheel",
             "rear_right_wheel_joint", "left_arm_joint", "pan"]
    assert guess_wheel_joints(names) == (["front_left_wheel", "rear_left_wheel_joint"],
                                         ["front_right_wheel", "rear_right_wheel_joint"])
    assert guess_wheel_joints(["fl_wheel_jnt", "bl_wheel_jnt", "fr_wheel_jnt", "br_wheel_jnt"]) \
        == (["fl_wheel_jnt", "bl_wheel_jnt"], ["fr_wheel_jnt", "br_wheel_jnt"])
    assert guess_wheel_joints(["left_motor", "right_motor", "tilt"]) == \
        (["left_motor"], ["right_motor"])
    assert guess_wheel_joints(["arm_1", "arm_2"]) == ([], [])
    assert parse_joint_list("a, -b,+c", "x") == [("a", 1.0), ("b", -1.0), ("c", 1.0)]
    assert parse_joint_list(None, "x") is None
    with pytest.raises(InputError, match="empty joint name"):
        parse_joint_list("a,,b", "left_joints")


def test_bag_errors(tmp_path, run):
    bag = write_bag(tmp_path / "run", run, extra_topics=[("/odom", "nav_msgs/msg/Odometry")])
    with pytest.raises(InputError, match="odom_topic: is ambiguous.*choose one with odom_topic"):
        load_log(bag, wheel_radius=RADIUS)
    assert len(load_log(bag, wheel_radius=RADIUS, odom_topic="/odom")) == 5
    with pytest.raises(InputError, match="wheel_topic: is not a topic of the bag"):
        load_log(bag, wheel_radius=RADIUS, wheel_topic="/joints", odom_topic="/odom")
    with pytest.raises(InputError, match="must be a sensor_msgs/JointState topic"):
        load_log(bag, wheel_radius=RADIUS, wheel_topic="/odom", odom_topic="/odom")
    with pytest.raises(InputError, match="wheel_radius: is needed"):
        load_log(bag, odom_topic="/odom")
    with pytest.raises(InputError, match=r"names joints that are not in /joint_states.*"
                                         r"joint names seen: front_left_wheel_joint"):
        load_log(bag, wheel_radius=RADIUS, odom_topic="/odom", left_joints="left_wheel")

    arms = write_bag(tmp_path / "arms", run, left=("shoulder",), right=("elbow",), extra=())
    with pytest.raises(InputError, match="no left wheel joints found.*joint names seen: "
                                         "shoulder, elbow"):
        load_log(arms, wheel_radius=RADIUS)

    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"not a bag at all")
    with pytest.raises(InputError, match="cannot be read as a ROS bag"):
        load_log(junk, wheel_radius=RADIUS)
    with pytest.raises(InputError, match="file not found"):
        read_bag(tmp_path / "none.bag", wheel_radius=RADIUS)


def test_no_overlap_and_no_ground_truth(tmp_path, run):
    pytest.importorskip("rosbags")
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_HUMBLE)
    only = tmp_path / "only_joints"
    with Writer(only, version=9) as w:
        c = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=ts)
        msg = ts.types["sensor_msgs/msg/JointState"](
            header=ts.types["std_msgs/msg/Header"](
                stamp=ts.types["builtin_interfaces/msg/Time"](sec=1, nanosec=0), frame_id=""),
            name=["left_wheel", "right_wheel"], position=np.zeros(2), velocity=np.ones(2),
            effort=np.zeros(0))
        w.write(c, 1, ts.serialize_cdr(msg, "sensor_msgs/msg/JointState"))
    with pytest.raises(InputError, match="no ground-truth .* topic in the bag"):
        load_log(only, wheel_radius=RADIUS)

    # wheel stamps from t = 1000 s, ground truth stamps from t = 5000 s: nothing in common
    a = write_bag(tmp_path / "a", run)
    b = write_bag(tmp_path / "b", run, t_offset=5000.0)
    from rosbags.highlevel import AnyReader

    mixed = tmp_path / "mixed"
    with AnyReader([a], default_typestore=ts) as ra, AnyReader([b], default_typestore=ts) as rb, \
            Writer(mixed, version=9) as w:
        cj = w.add_connection("/joint_states", "sensor_msgs/msg/JointState", typestore=ts)
        cg = w.add_connection("/ground_truth", "nav_msgs/msg/Odometry", typestore=ts)
        for _con, t, raw in ra.messages([c for c in ra.connections if c.topic == "/joint_states"]):
            w.write(cj, t, raw)
        for _con, t, raw in rb.messages([c for c in rb.connections if c.topic == "/ground_truth"]):
            w.write(cg, t, raw)
    with pytest.raises(InputError, match="too few samples where wheel speeds"):
        load_log(mixed, wheel_radius=RADIUS)


def test_calibrate_a_bag_from_the_command_line_and_export(tmp_path, run, truth, run_cli):
    # a ROS 2 bag of the Husky's dynamic model (five held commands) -> equivalent fit ->
    # diff_drive_controller YAML. Reference: the least-squares b_eq of the truth's steady
    # states, 1/b_eq = sum(d r) / sum(d^2) with d = v2 - v1 (yaw = d / b_eq, eq. 3.2).
    import json

    import yaml

    bag = write_bag(tmp_path / "run", run, extra_topics=(("/odom_wheels",
                                                           "nav_msgs/msg/Odometry"),))
    fit = tmp_path / "fit.json"
    status, out, err = run_cli("calibrate", bag, "--robot", "husky", "--model", "equivalent",
                               "--odom-topic", "/ground_truth", "--window", "1.0",
                               "--settle", "0.5", "-o", fit)
    assert status == 0, err
    d = np.array(V2) - np.array(V1)
    b_ref = float(np.sum(d * d) / np.sum(d * truth.yaw_rate))
    got = json.loads(fit.read_text())
    # five windows; the last (v1 = v2 = 0) is at rest and is not fitted
    assert got["model"] == "equivalent" and got["data"]["n_windows"] == 4
    assert got["parameters"]["b_eq"] == pytest.approx(b_ref, rel=1e-3)
    status, out, err = run_cli("export", "ros2-control", "--fit", fit, "--wheel-radius", RADIUS)
    assert status == 0, err
    params = yaml.safe_load(out)["diff_drive_controller"]["ros__parameters"]
    assert params["wheel_radius"] == pytest.approx(RADIUS)
    gain = got["parameters"]["forward_gain"]
    # the effective separation the controller uses is b_eq corrected by the forward gain
    assert params["wheel_separation"] * params["wheel_separation_multiplier"] == \
        pytest.approx(gain * got["parameters"]["b_eq"], rel=1e-6)


def test_calibrate_bag_needs_the_ground_truth_topic_named(tmp_path, run, run_cli):
    bag = write_bag(tmp_path / "run", run, extra_topics=(("/odom_wheels",
                                                           "nav_msgs/msg/Odometry"),))
    status, _, err = run_cli("calibrate", bag, "--robot", "husky", "--model", "equivalent")
    assert status == 2 and err.count("\n") == 1 and "odom" in err
