"""The verification report (``skidsteer report``, issue 3): contents, files, a real browser."""

import html.parser
import json
import os
import shutil
from pathlib import Path

import markupsafe
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


class _Page(html.parser.HTMLParser):
    """Collects image sources, links, scripts and text of an HTML page."""

    def __init__(self):
        super().__init__()
        self.images, self.hrefs, self.scripts, self.text, self.tags = [], [], 0, [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        if tag == "img":
            self.images.append(a.get("src"))
        if tag in ("a", "link"):
            self.hrefs.append(a.get("href"))
        if tag == "script":
            self.scripts += 1

    def handle_data(self, data):
        self.text.append(data)


def _parse(path):
    p = _Page()
    p.feed(Path(path).read_text(encoding="utf-8"))
    return p


def _colours(img) -> int:
    """Number of distinct RGB colours of an image array (floats in 0..1)."""
    rgb = np.round(img[..., :3] * 255).astype(np.int64)
    return int(np.unique(rgb[..., 0] * 65536 + rgb[..., 1] * 256 + rgb[..., 2]).size)


@pytest.fixture(scope="session")
def utar_report(tmp_path_factory):
    """The preset's report at grid 21, built once even across pytest-xdist workers (they
    share the parent of their base temporary folders; a file lock serialises the build)."""
    import fcntl
    from types import SimpleNamespace

    from skidsteer.report.build import build_report

    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent
    out = root / "utar-report"
    done = root / "utar-report.json"
    with open(root / "utar-report.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            steps = []
            result = build_report("utar", out, grid=21, progress=steps.append)
            done.write_text(json.dumps({**result.to_dict(), "steps": steps}))
    d = json.loads(done.read_text())
    result = SimpleNamespace(path=Path(d["path"]), figures=[Path(f) for f in d["figures"]],
                             numbers=d["numbers"], success=d["success"], message=d["message"])
    return result, d["steps"]


# ----- the report for the preset ----------------------------------------------------------
def test_report_is_written_with_every_step(utar_report):
    from skidsteer.report.build import REPORT_STEPS

    result, steps = utar_report
    assert result.success, result.message
    assert result.path.name == "report.html" and result.path.is_file()
    assert tuple(steps) == REPORT_STEPS


def test_every_image_exists_beside_the_page_and_nothing_is_fetched(utar_report):
    result, _ = utar_report
    page = _parse(result.path)
    assert len(page.images) == 7                # robot, Fig. 8, Fig. 9, map, b_eq, 2 manoeuvre
    for src in page.images:
        assert "/" not in src and src.endswith(".png"), src      # relative, beside the page
        assert (result.path.parent / src).is_file(), src
    assert sorted(page.images) == sorted(Path(f).name for f in result.figures)
    text = result.path.read_text(encoding="utf-8")
    assert page.scripts == 0
    assert "http://" not in text and "https://" not in text       # no external URLs
    assert all(h.startswith("#") or not h.startswith(("http", "//")) for h in page.hrefs)
    assert "@import" not in text and "url(" not in text           # no fonts or CSS fetched


def test_every_figure_is_a_non_blank_png(utar_report):
    import matplotlib.image as mpimg

    result, _ = utar_report
    for f in result.figures:
        img = mpimg.imread(f)
        assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 500, f
        assert img[..., :3].std() > 0.05, f     # not a single colour
        # a figure uses many colours: at least 20 distinct RGB values
        assert _colours(img) > 20


def test_paper_numbers_in_the_report(utar_report):
    result, _ = utar_report
    n = result.numbers
    e1, e2 = n["experiments"]
    # MODEL.md, "What the paper reports": simulated |yaw rate| 0.30 and 0.14 rad/s, COG speed
    # 0.007 and 0.06 m/s, radius 0.025 and 0.4 m. Our model reproduces them within 10 %
    # (exp. 2 yaw rate: 0.1487 against the paper's 0.14, which it prints to two digits).
    assert e1["yaw_rate"] == pytest.approx(0.30, rel=0.02)
    assert e1["speed"] == pytest.approx(0.007, rel=0.10)
    assert e1["radius"] == pytest.approx(0.025, rel=0.05)
    assert e2["yaw_rate"] == pytest.approx(0.14, rel=0.07)
    assert e2["speed"] == pytest.approx(0.06, rel=0.02)
    assert e2["radius"] == pytest.approx(0.4, rel=0.02)
    # MODEL.md section 3 and the paper's Table 1 corner: f3(-0.5, 0.5) = 1.24 rad/s, so
    # b_eq = (v2 - v1)/f3 = 1.0/1.24 = 0.806 m at spin in place (eq. 3.2), not 1.24 m; the
    # report's b_eq at spin in place is at +-0.25 m/s (MODEL.md, "Notes"), which differs
    # from the corner's by less than the paper's rounding
    spin = n["b_eq_spin_in_place"]
    assert spin["spin_speed"] == 0.25
    assert spin["b_eq"] == pytest.approx(1.0 / 1.24, rel=0.005)
    assert spin["chi"] == pytest.approx(spin["b_eq"] / 0.5)
    assert n["yaw_rate_per_speed_difference"] == pytest.approx(1.24, abs=0.005)
    assert n["speed_range"] == 0.5            # U.T.A.R. has no max_wheel_speed: the paper's
    # Linear friction (P = C u, eq. 2.4, all slips below mu0 W/C): eq. 3.1 at spin in place
    # without the centripetal terms (order M r^2/C, ~1e-9 here) gives sum S = 0, so
    # V_S = -r mean(x_i), and the yaw moment balance
    # C b (v2 - v1) = C r (b^2 + sum x_i^2 - (sum x_i)^2/4) = C r (b^2 + a^2), so
    # b_eq = b + a^2/b = 0.5 + 0.16/0.5 = 0.82 m, whatever p (closed form).
    assert n["b_eq_linear_friction"] == pytest.approx(0.82)
    assert n["b_eq_spin_smallest"]["b_eq"] == pytest.approx(0.82, rel=1e-6)
    text = result.path.read_text(encoding="utf-8")
    assert "1.24" in text and "Fig. 8" in text and "Fig. 9" in text


def test_table1_layout_in_html(utar_report):
    """The f3 table has the paper's layout: rows v1 from +0.5 down, columns v2 from -0.5 up;
    its corner (v1 = -0.5, v2 = +0.5) is the paper's 1.24 rad/s (Table 1)."""
    result, _ = utar_report
    text = result.path.read_text(encoding="utf-8")
    start = text.index("yaw_rate [rad/s]: rows v1")
    table = text[start:text.index("</table>", start)]
    rows = table.split("<tr>")[2:]               # after the caption row and the header row
    assert len(rows) == 11
    first_cells = [r.split("</th>")[0].split(">")[-1] for r in rows]
    assert first_cells[0] == "+0.5" and first_cells[-1] == "-0.5"
    last_row_values = [c.split(">")[-1] for c in rows[-1].split("</td>")[:-1]]
    assert last_row_values[-1] == "1.24"          # f3(v1=-0.5, v2=+0.5), the paper's corner
    assert last_row_values[0] == "0.00"           # f3(-0.5, -0.5): straight, no yaw


def test_manoeuvre_spec_and_verdict(utar_report):
    from skidsteer.report.build import MANOEUVRE, MANOEUVRE_DURATION

    result, _ = utar_report
    assert MANOEUVRE_DURATION >= 60.0
    kinds = set()
    for _, v1, v2, _label in MANOEUVRE:
        assert abs(v1) <= 0.5 and abs(v2) <= 0.5
        # every speed is a node of the paper's grid (step 0.1 m/s), so the map is exact there
        assert abs(v1 * 10 - round(v1 * 10)) < 1e-9 and abs(v2 * 10 - round(v2 * 10)) < 1e-9
        if v1 == v2 > 0:
            kinds.add("forward")
        elif v1 == v2 < 0:
            kinds.add("reverse")
        elif v1 == -v2 != 0:
            kinds.add("spin ccw" if v2 > 0 else "spin cw")
        elif v1 * v2 >= 0 and v1 != v2:
            kinds.add("turn left" if v2 > v1 else "turn right")
    assert {"forward", "reverse", "spin ccw", "spin cw", "turn left", "turn right"} <= kinds
    m = result.numbers["manoeuvre"]
    qk = m["quasi-kinematic model (sec. 3)"]
    dd = m["ideal differential drive (sec. 1)"]
    # the quasi-kinematic model tracks the dynamic model far better than eq. 1.1
    assert qk["final_position_error"] < 0.05 * dd["final_position_error"]
    assert qk["max_abs_heading_error"] < 0.1 < dd["max_abs_heading_error"]
    text = result.path.read_text(encoding="utf-8")
    assert "paper&#x27;s claim" in text or "paper's claim" in text
    assert f"{qk['final_position_error']:.3f} m" in text


def test_compare_models_first_segment_closed_form(utar):
    """Segment 1 is straight at 0.4 m/s for 10 s: the differential drive reaches x = 4 m
    exactly (eq. 1.1, 1.2); the dynamic model lags it by the distance lost while it
    accelerates, which the quasi-kinematic model (jumping to the steady twist) also skips."""
    from skidsteer.kinematic.qkmap import SteadyStateMap
    from skidsteer.report.build import compare_models

    c = compare_models(utar, SteadyStateMap.build(utar), duration=10.0)
    assert c.success
    dd = c.trajectories["ideal differential drive (sec. 1)"]
    assert dd.x[-1] == pytest.approx(4.0, abs=1e-9) and abs(dd.y[-1]) < 1e-12
    dyn = c.trajectories[c.reference]
    lag = 4.0 - dyn.x[-1]
    assert 0 < lag < 0.4 * 1.0                   # less than a second's worth of travel
    err = c.errors["quasi-kinematic model (sec. 3)"]
    assert err["position"][0] == 0.0 and err["heading"][0] == 0.0
    assert err["position"][-1] == pytest.approx(lag, rel=1e-3)


def test_b_eq_grid_masks_the_diagonal(utar):
    from skidsteer.kinematic.equivalent import equivalent_drive
    from skidsteer.kinematic.qkmap import SteadyStateMap
    from skidsteer.report.build import b_eq_grid

    m = SteadyStateMap.build(utar, [-0.5, 0.0, 0.5], [-0.5, 0.0, 0.5])
    beq, undefined = b_eq_grid(m)
    assert undefined.tolist() == np.eye(3, dtype=bool).tolist()
    assert np.all(np.isnan(beq[undefined])) and np.all(np.isfinite(beq[~undefined]))
    # eq. 3.2 at spin in place, v1 = -0.5, v2 = +0.5, equals equivalent_drive's b_eq
    assert beq[0, 2] == pytest.approx(equivalent_drive(utar, spin_speed=0.5).b_eq, rel=1e-9)


# ----- a TOML robot, through the command line ---------------------------------------------
def test_report_for_a_toml_robot_through_the_cli(tmp_path, run_cli):
    """In this process (the entry point `python -m skidsteer` is run by test_progress and
    test_atomic): standard output and error are not a terminal, as in a pipe."""
    from skidsteer import Robot

    rob = Robot.preset("utar").replace(name='<b>Big & "wide"</b>', mass=90.0, track=0.62,
                                       wheelbase=0.55, cog_position=0.45)
    toml = tmp_path / "big.toml"
    toml.write_text(rob.to_toml(), encoding="utf-8")
    out = tmp_path / "out"
    status, stdout, stderr = run_cli("report", "--robot", toml, "--out", out, "--grid", "11")
    assert status == 0, stderr
    assert stdout.strip() == str(out / "report.html")
    assert "\x1b[" not in stderr and "report" not in stderr  # no bar off a terminal
    text = (out / "report.html").read_text(encoding="utf-8")
    assert str(markupsafe.escape(rob.name)) in text    # the name, escaped
    assert "&lt;b&gt;Big &amp; " in text and "<b>Big" not in text
    page = _parse(out / "report.html")
    for src in page.images:
        assert (out / src).is_file(), src
    # its own contact points (MODEL.md "The robot"): wheel 1 at (p a, b/2) = (0.2475, 0.31)
    assert "+0.2475" in text and "+0.3100" in text
    # and its own loads: front wheels M g (1 - p)/2 = 90 * 9.81 * 0.55 / 2 = 242.80 N
    assert "242.80" in text
    # not the paper's robot (issue 15): its own results, the paper's columns labelled as
    # U.T.A.R.'s for comparison only, and no conclusion about the paper's 1.24 m
    from skidsteer.kinematic.equivalent import equivalent_drive

    assert "Not the paper&#39;s robot." in text or "Not the paper's robot." in text
    assert "U.T.A.R. simulated (paper)" in text and "it is not compared here" in text
    assert "1.24 is the reciprocal" not in text and "paper value 1.24 m" not in text
    assert markupsafe.escape(equivalent_drive(rob).text()) in text
    # the maps span its track per second, rounded up: 0.62 m -> +-0.7 m/s
    assert "grid over [−0.7, 0.7]² m/s" in text


def test_the_one_b_eq_is_on_the_page(utar_report):
    """The report prints b_eq at spin in place as every command does (format_b_eq)."""
    from skidsteer.kinematic.equivalent import equivalent_drive

    result, _ = utar_report
    text = result.path.read_text(encoding="utf-8")
    line = equivalent_drive("utar").text()
    assert line == result.numbers["b_eq_spin_in_place"]["text"] and line in text
    assert "0.8063" not in text and "0.8065" not in text


def test_speed_range_of_the_maps():
    from types import SimpleNamespace

    from skidsteer import Robot
    from skidsteer.report.sections.maps import default_speed_range, table_axis

    # a robot file with max_wheel_speed (a key another change may add): the maps use it
    assert default_speed_range(SimpleNamespace(track=1.136, max_wheel_speed=2.35)) == 2.35
    # else the track per second rounded up to 0.1 m/s, at least the paper's 0.5 m/s
    assert default_speed_range(Robot.preset("utar")) == 0.5
    assert default_speed_range(Robot.preset("warthog")) == 1.2       # b = 1.13642 m
    assert default_speed_range(Robot.preset("husky")) == 0.6         # b = 0.5708 m
    assert table_axis(0.5).tolist() == pytest.approx(np.linspace(-0.5, 0.5, 11).tolist())
    assert table_axis(2.0)[[0, 5, -1]].tolist() == [-2.0, 0.0, 2.0]


@pytest.mark.parametrize("lo, hi", [(-0.036, 0.036), (0.7964, 0.8202), (-1.24, 1.24),
                                    (1.8535, 1.8727)])
def test_contour_labels_read_differently(lo, hi):
    # the f2 range of U.T.A.R.'s map (+-0.036 m/s), its b_eq range, its f3 range, and the
    # Warthog's b_eq range: no two contour labels alike, zero exactly zero
    from skidsteer.report.figures import contour_levels

    levels, fmt = contour_levels(lo, hi)
    labels = [fmt % v for v in levels]
    assert len(levels) >= 3 and len(set(labels)) == len(labels)
    assert all(lo < v < hi for v in levels)
    assert not any(lab.startswith("-") and float(lab) == 0 for lab in labels)


def test_quiet_and_bad_grid(run_cli, tmp_path):
    status, out, err = run_cli("report", "--out", tmp_path / "q", "--grid", "5", "--quiet")
    assert status == 0 and out == "" and err == ""
    assert (tmp_path / "q" / "report.html").is_file()
    status, out, err = run_cli("report", "--out", tmp_path / "r", "--grid", "2")
    assert status == 2
    assert err.startswith("skidsteer: error: grid: must be a whole number >= 3")
    f = tmp_path / "file"
    f.write_text("x")
    status, out, err = run_cli("report", "--out", f)
    assert status == 2 and "skidsteer: error:" in err


def test_progress_bar_on_a_terminal(tmp_path):
    """On a terminal (a pseudo-terminal here) the command draws a rich progress bar."""
    pytest.importorskip("pty")
    from helpers import run_skidsteer

    status, out, drawn = run_skidsteer(["report", "--out", tmp_path / "t", "--grid", "5"],
                                       tmp_path, terminal=True, timeout=120)
    assert status == 0
    assert "report" in drawn and "/10" in drawn    # "report <step> ... k/10"
    assert out.strip().endswith("report.html")


# ----- a real headless browser ------------------------------------------------------------
@pytest.fixture(scope="module")
def browser():
    """Headless Chromium driven by Selenium through Debian's chromium-driver, with the
    browser's console log (errors, failed loads, uncaught exceptions) recorded."""
    exe, driver = shutil.which("chromium"), shutil.which("chromedriver")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        webdriver = None
    if exe is None or driver is None or webdriver is None:
        what = ("Debian's 'chromium' and 'chromium-driver' (apt-get install chromium "
                "chromium-driver) and selenium (pip install -e '.[test]')")
        if os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no"):
            pytest.fail(f"CI is set but the browser test cannot run; it needs {what}")
        pytest.skip(f"the browser test needs {what}; it runs in CI")
    opts = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--no-first-run", "--disable-extensions", "--hide-scrollbars"):
        opts.add_argument(arg)
    opts.binary_location = exe
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(options=opts, service=Service(driver))
    yield d
    d.quit()


def _open_in_browser(d, url, width=1200, height=3000):
    """Load ``url``; return (console errors, [[src, complete, naturalWidth]], screenshot)."""
    d.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
        "width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
    d.get_log("browser")                        # forget what an earlier page logged
    d.get(url)                                  # returns once the load event has fired
    images = d.execute_script("return Array.from(document.images).map("
                              "i => [i.getAttribute('src'), i.complete, i.naturalWidth])")
    shot = d.get_screenshot_as_png()
    errors = [e["message"] for e in d.get_log("browser") if e["level"] == "SEVERE"]
    return errors, images, shot


def test_browser_check_catches_errors(browser, tmp_path):
    """Control: the browser check does see a missing image, console.error and an exception."""
    page = tmp_path / "bad.html"
    page.write_text('<html><body><p>x</p><img src="missing.png">'
                    '<script>console.error("boom"); notDefined();</script></body></html>')
    errors, images, _ = _open_in_browser(browser, page.as_uri(), 400, 300)
    assert images == [["missing.png", True, 0]]
    text = " ".join(errors)
    assert "ERR_FILE_NOT_FOUND" in text and "boom" in text and "Uncaught" in text


def test_report_opens_in_a_real_browser(browser, utar_report, tmp_path):
    import matplotlib.image as mpimg

    result, _ = utar_report
    errors, images, shot = _open_in_browser(browser, result.path.resolve().as_uri())
    assert errors == []
    assert len(images) == 7
    for src, complete, width in images:
        assert complete and width > 0, src            # every image loaded and decoded
    png = tmp_path / "screenshot.png"
    png.write_bytes(shot)
    img = mpimg.imread(png)
    assert img.shape[:2] == (3000, 1200)
    rgb = img[..., :3]
    assert rgb.std() > 0.05                            # not blank
    assert _colours(img) > 100
    # the header band is dark blue, the body white: the page was laid out with its CSS
    assert rgb[20, 600].mean() < 0.5 and rgb[-5, 5].mean() > 0.9


@pytest.mark.parametrize("preset, n_bars", [("osr", 6), ("bunker", 2)])
def test_sketch_draws_every_wheel_or_track(preset, n_bars, tmp_path, monkeypatch):
    # issue 13: the top view draws a six-wheel robot's six wheels (presets: osr, NASA JPL
    # Open Source Rover) and a tracked robot's two tracks (bunker), not four wheels
    import skidsteer as ss
    from matplotlib.patches import Rectangle
    from skidsteer.report import figures

    seen = {}
    real = figures.save_figure

    def keep(fig, path):
        seen["fig"] = fig
        return real(fig, path)

    monkeypatch.setattr(figures, "save_figure", keep)
    robot = ss.Robot.preset(preset)
    out = figures.plot_chassis(robot, tmp_path / "sketch.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ax = seen["fig"].axes[0]
    bars = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert len(bars) == n_bars
    labels = " ".join(t.get_text() for t in ax.texts)
    if preset == "osr":   # every wheel's load is printed, and they balance the weight
        loads = robot.wheel_loads()
        assert all(f"{w:.1f} N" in labels for w in loads)
        assert loads.sum() == pytest.approx(robot.mass * robot.gravity, rel=1e-12)


def test_robot_section_describes_the_layout(tmp_path):
    # issue 13: the report's robot section does not call a tracked robot four wheels
    import skidsteer as ss
    from skidsteer.report.sections.robot import context

    ctx = context(ss.Robot.preset("bunker"), "robot.png")
    assert ctx["layout"].startswith("a rigid chassis on two tracks") and not ctx["paper_layout"]
    assert ctx["n_points"] == 24
    ctx = context(ss.Robot.preset("utar"), "robot.png")
    assert "four wheels" in ctx["layout"] and ctx["paper_layout"]
