"""The Node.js controller (clients/js/controller.js) against a real arena-server: it joins, moves its robot,
answers every lockstep tick (nobody is broken) and exits 0 on end."""
from __future__ import annotations

import json
import subprocess

import arena_run as R


def test_js_controller_joins_and_moves(server_bin, node_bin, tmp_path):
    server = R.start_server("--time-limit", "15", robots=2, metrics=tmp_path / "m.json")
    try:
        procs = [subprocess.Popen([node_bin, str(R.ROOT / "clients" / "js" / "controller.js"), "--server",
                                   server.address, "--name", f"js-{i}"], stderr=subprocess.PIPE, text=True)
                 for i in range(2)]
        statuses = [p.wait(60) for p in procs]
        errors = [p.stderr.read() for p in procs]
        assert server.wait(30) == 0
    finally:
        server.stop()
    assert statuses == [0, 0], errors
    m = server.metrics()
    assert m["end_reason"] == "time_limit" and m["ticks"] == 150
    assert m["broken_robots"] == 0  # every tick answered within the deadline
    robots = m["per_robot"]
    assert sorted(r["controller"] for r in robots) == ["js-0", "js-1"]
    assert all(r["odometer_m"] > 5.0 for r in robots), [r["odometer_m"] for r in robots]


def test_js_controller_gives_up_on_a_refused_join(server_bin, node_bin):
    server = R.start_server(robots=1)
    try:
        first = subprocess.Popen([node_bin, str(R.ROOT / "clients" / "js" / "controller.js"), "--server",
                                  server.address])
        import time
        time.sleep(0.5)
        second = subprocess.run([node_bin, str(R.ROOT / "clients" / "js" / "controller.js"), "--server",
                                 server.address, "--count", "1"], capture_output=True, text=True, timeout=20)
        assert second.returncode == 1 and "robot_taken" in second.stderr
        first.terminate()
        first.wait(10)
    finally:
        server.stop()


def test_js_constants_equal_constants_json(node_bin):
    from test_constants import shared_constants
    script = R.ROOT / "clients" / "js" / "controller.js"
    out = subprocess.run([node_bin, "-e", f"process.stdout.write(JSON.stringify(require({str(script)!r})))"],
                         capture_output=True, text=True, timeout=20, check=True).stdout
    js = json.loads(out)
    js["VERSION"] = js.pop("PROTOCOL")
    shared = shared_constants()
    assert set(js) <= set(shared), f"controller.js constants not in constants.json: {set(js) - set(shared)}"
    assert js == {name: shared[name] for name in js}


def test_js_crumb_mac_matches_the_golden_vectors(node_bin):
    """clients/js/crumb_mac.js against every case of protocol/examples/cases.json with a key (section 9)."""
    script = r"""
const { signDatagram, verifyDatagram } = require(process.argv[1]);
const cases = JSON.parse(require('fs').readFileSync(process.argv[2], 'utf8')).cases.filter(c => 'key' in c);
let bad = 0;
for (const c of cases) {
  const v = verifyDatagram(Buffer.from(c.line), c.key);
  if ((v !== null) !== c.authentic) { bad++; console.log('verify', c.name); }
  if (c.signs !== undefined) {
    if (!signDatagram(c.signs, c.key).equals(Buffer.from(c.line))) { bad++; console.log('sign', c.name); }
    if (v === null || !v.equals(Buffer.from(c.signs))) { bad++; console.log('signed text', c.name); }
  }
}
console.log(`${cases.length} cases, ${bad} bad`);
process.exit(bad || cases.length === 0 ? 1 : 0);
"""
    done = subprocess.run([node_bin, "-e", script, str(R.ROOT / "clients" / "js" / "crumb_mac.js"),
                           str(R.ROOT / "protocol" / "examples" / "cases.json")], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "4 cases, 0 bad" in done.stdout
