"""The viewer page in a real browser (headless Chromium driven by Selenium): a live lockstep run
and its replay, drawn where the server and the recording put the robots (docs/viewer.md).
Screenshots go to the build's test-output/viewer folder."""
from __future__ import annotations

import shutil
import time
from pathlib import Path

import pytest

import arena_run
import viewer_run

SHOTS = arena_run.BIN.parent / "test-output" / "viewer"
BODY = [(40, 180, 230), (250, 210, 40), (120, 120, 120)]  # plain, loaded, broken (viewer.js)

# one script call, so that no frame arrives between reading the poses and the pixels; each robot's
# pixel is on its axis behind the centre, clear of the heading line (ahead of the centre) and of
# the outline (2 px wide, red, on a stalled robot)
DRAWN = """
const d = window.arena.drawn;
if (!d) return null;
const half = 0.5 * window.arena.map.footprint_m;
return {tick: d.tick, robots: d.robots, pixels: d.robots.map(([x, y, a]) =>
  window.arena.pixel(x - 0.4 * half * Math.cos(a), y - 0.4 * half * Math.sin(a)))};
"""
# the canvas calls of the next frame drawn, in order: the fills (robots among them) and the labels
CALLS = """
const done = arguments[arguments.length - 1], ctx = document.getElementById("view").getContext("2d");
const log = [], kept = {fill: ctx.fill, fillText: ctx.fillText, fillRect: ctx.fillRect};
ctx.fill = function (...a) { log.push("fill"); return kept.fill.apply(this, a); };
ctx.fillText = function (...a) { log.push("text " + a[0]); return kept.fillText.apply(this, a); };
ctx.fillRect = function (...a) { log.push("rect"); return kept.fillRect.apply(this, a); };
const tick = window.arena.drawn.tick;
const wait = () => {
  if (window.arena.drawn.tick === tick) return setTimeout(wait, 10);
  Object.assign(ctx, kept);
  done(log);
};
wait();
"""
# a click on a robot as the canvas drawn now shows it
CLICK = """
const i = arguments[0], r = window.arena.frame.robots[i], c = document.getElementById("view");
const [sx, sy] = window.arena.worldToScreen(r[0], r[1]), box = c.getBoundingClientRect();
c.dispatchEvent(new MouseEvent("click", {bubbles: true, clientX: box.left + sx, clientY: box.top + sy}));
return window.arena.selected;
"""


@pytest.fixture(scope="module")
def browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("selenium is not installed (scripts/setup installs it)")
    chromium, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if not chromium or not driver:
        pytest.skip("no chromium and chromedriver (Debian packages chromium, chromium-driver; scripts/setup)")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1100,800", "--force-device-scale-factor=1"):
        options.add_argument(arg)
    d = webdriver.Chrome(service=Service(driver), options=options)
    d.set_script_timeout(10)
    yield d
    d.quit()


def wait_for(predicate, timeout_s: float = 20.0, what: str = ""):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def check_drawn(drawn: dict, recorded: dict) -> None:
    """The robots drawn are the recorded ones of that tick, exactly, and painted where they are."""
    assert [r[:3] for r in recorded["r"]] == drawn["robots"], f"tick {drawn['tick']}"
    for i, pixel in enumerate(drawn["pixels"]):
        assert min(sum(abs(p - q) for p, q in zip(pixel, body)) for body in BODY) < 40, (i, pixel)


@pytest.fixture(scope="module")
def live_run(browser, tmp_path_factory):
    """A lockstep run of 4 Ant robots with a viewer and a recording, watched in the browser, then stopped."""
    tmp = tmp_path_factory.mktemp("viewer")
    recording = tmp / "run.jsonl.gz"
    s = viewer_run.start_server("--viewer", "0", "--record", str(recording), "--time-limit", "100000",
                                log=tmp / "server.log", robots=4)
    controllers = viewer_run.cpp_controllers(f"127.0.0.1:{s.tcp_port}", 4)
    seen = {}
    try:
        browser.get(s.url)
        first = wait_for(lambda: browser.execute_script(DRAWN), what="a drawn frame")
        later = wait_for(lambda: (d := browser.execute_script(DRAWN)) and d["tick"] > first["tick"] + 10 and d,
                         what="time to advance")
        seen["first"], seen["later"] = first, later
        seen["calls"] = browser.execute_async_script(CALLS)
        # click each robot until one is hit (robots move between frames; the click uses the frame drawn)
        selected = browser.execute_script(CLICK, 0)
        assert selected == 0, "the click on robot 0 selected it"
        seen["sonar"] = wait_for(lambda: browser.execute_script(
            "const a = window.arena; return a.drawn && a.drawn.selected === 0 && a.detail && a.detail.robot === 0"
            " && a.drawn.rays.sonar.length > 0 && {rays: a.drawn.rays.sonar.length,"
            " listed: document.querySelectorAll('#d-sonar li').length, controller: a.detail.controller};"),
            what="robot 0's sonar drawn")
        SHOTS.mkdir(parents=True, exist_ok=True)
        browser.save_screenshot(str(SHOTS / "live.png"))
        print(f"screenshot: {SHOTS / 'live.png'}")
    finally:
        s.stop()
        for c in controllers:
            c.wait(30)
    return seen, viewer_run.read_recording(recording), recording, tmp


def test_live_page_draws_the_server_poses_and_time_advances(live_run):
    seen, rec, _, _ = live_run
    assert rec["end"]["end"] == "sigterm"
    assert seen["later"]["tick"] > seen["first"]["tick"]
    for drawn in (seen["first"], seen["later"]):
        check_drawn(drawn, rec["ticks"][drawn["tick"]])


def test_zone_names_are_drawn_over_the_robots(live_run):
    # a frame starts by clearing the canvas (a rect), and the log ends with a whole frame (a draw
    # runs at once); in it the robots' fills all come before the zones' names, which no robot may
    # hide (the robots start in "home")
    calls = live_run[0]["calls"]
    assert "rect" in calls, calls
    frame = calls[len(calls) - 1 - calls[::-1].index("rect"):]
    texts = [i for i, c in enumerate(frame) if c.startswith("text ")]
    fills = [i for i, c in enumerate(frame) if c == "fill"]
    assert [frame[i] for i in texts] == ["text home", "text goal"]
    assert len(fills) >= 4, "the 4 robots' bodies"
    assert max(fills) < min(texts), frame


def test_clicking_a_robot_shows_its_sonar(live_run):
    sonar = live_run[0]["sonar"]
    assert sonar == {"rays": 7, "listed": 7, "controller": "ant"}


def test_replay_page_shows_the_recorded_poses_at_a_tick(browser, live_run):
    _, rec, recording, tmp = live_run
    tick = sorted(rec["ticks"])[len(rec["ticks"]) // 2]
    r = viewer_run.start_replay(recording, tmp / "replay.log")
    try:
        browser.get(r.url)
        wait_for(lambda: browser.execute_script("return window.arena.map && window.arena.map.replay"),
                 what="the replay's map")
        browser.execute_script("window.arena.send({pause: true}); window.arena.send({seek: arguments[0]});", tick)
        drawn = wait_for(lambda: (d := browser.execute_script(DRAWN)) and d["tick"] == tick and d,
                         what=f"tick {tick} drawn")
        check_drawn(drawn, rec["ticks"][tick])
        assert browser.execute_script("return Number(document.getElementById('slider').value)") == tick
        SHOTS.mkdir(parents=True, exist_ok=True)
        browser.save_screenshot(str(SHOTS / "replay.png"))
    finally:
        r.stop()
