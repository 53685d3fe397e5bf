#!/usr/bin/env node
// A minimal Arena controller in Node.js (20+, no npm dependencies), written from protocol/PROTOCOL.md:
// it joins, wanders using the sonar, answers every sensor tick (so it is lockstep-safe), and exits on `end`.
//
//   node clients/js/controller.js --server HOST:PORT [--name NAME] [--speed M_PER_S] [--count N]
//
// Exit status: 0 after `end`; 1 when the join is refused, on a fatal error, or when the server closes the
// connection without `end`.
'use strict';

const net = require('net');

// copies of protocol/constants.json; tests/python/test_constants.py keeps them equal
const PROTOCOL = '1.3';
const MAX_LINE_BYTES = 65536; // section 12: a line is at most 65536 bytes, terminator excluded
const SONAR_BEAMS = 7;
const SONAR_MAX_RANGE_M = 5.0;

function parseArgs(argv) {
  const args = { server: null, name: 'js-wander', speed: 1.0, count: 1 };
  for (let i = 0; i < argv.length; i++) {
    const key = argv[i];
    const value = argv[i + 1];
    if (key === '--server') args.server = value;
    else if (key === '--name') args.name = value;
    else if (key === '--speed') args.speed = Number(value);
    else if (key === '--count') args.count = Number(value);
    else if (key === '--seed' || key === '--robot') { /* accepted for launcher compatibility; unused */ }
    else if (key === '-h' || key === '--help') {
      process.stdout.write('usage: node controller.js --server HOST:PORT [--name NAME] [--speed M_PER_S] [--count N]\n');
      process.exit(0);
    } else {
      process.stderr.write(`controller.js: unknown option ${key}\n`);
      process.exit(2);
    }
    i++;
  }
  // "HOST:PORT", or the first line arena-server prints ("... tcp=HOST:PORT ...")
  const m = args.server && (/tcp=([^ :]+):(\d+)/.exec(args.server) || /^([^ :]+):(\d+)$/.exec(args.server.trim()));
  if (!m) {
    process.stderr.write('controller.js: --server HOST:PORT is required\n');
    process.exit(2);
  }
  args.host = m[1];
  args.port = Number(m[2]);
  return args;
}

// the wander policy: sonar_m has 7 ranges at -90, -30, -15, 0, 15, 30, 90 degrees (index 0 is the right side)
function wander(sensor, cruise) {
  const sonar = Array.isArray(sensor.sonar_m) && sensor.sonar_m.length === SONAR_BEAMS
    ? sensor.sonar_m : new Array(SONAR_BEAMS).fill(SONAR_MAX_RANGE_M);
  const right = Math.min(sonar[0], sonar[1], sonar[2]);
  const left = Math.min(sonar[4], sonar[5], sonar[6]);
  const front = Math.min(sonar[1], sonar[2], sonar[3], sonar[4], sonar[5]);
  let speed;
  let turn;
  if (sonar[3] < 1.0 || front < 0.7) {
    speed = 0; // blocked: turn in place toward the more open side (left is positive)
    turn = left >= right ? 1.5 : -1.5;
  } else {
    speed = cruise; // cruise, drifting away from the nearer side
    turn = (right < 2.0 ? 0.3 : 0) - (left < 2.0 ? 0.3 : 0);
  }
  // demands MUST be finite JSON numbers (section 6)
  if (!Number.isFinite(speed)) speed = 0;
  if (!Number.isFinite(turn)) turn = 0;
  return { speed, turn };
}

function main() {
  const args = parseArgs(process.argv.slice(2));
  const socket = net.connect({ host: args.host, port: args.port });
  socket.setNoDelay(true);
  let buffer = Buffer.alloc(0);
  let discarding = false; // inside an over-long line, dropping bytes up to the next "\n"
  let joined = false;
  let ended = false;
  let exitCode = 1;
  const owned = new Set();

  const send = (message) => {
    if (!socket.destroyed) socket.write(JSON.stringify(message) + '\n');
  };
  const finish = (code) => {
    exitCode = code;
    socket.end(); // flush, then close even if the server keeps its side open
    setTimeout(() => socket.destroy(), 100);
  };

  const handle = (message) => {
    switch (message.type) {
      case 'hello': {
        // a different MAJOR cannot be spoken; a different MINOR is fine (section 1)
        const major = String(message.protocol || '').split('.')[0];
        if (major !== PROTOCOL.split('.')[0]) {
          process.stderr.write(`controller.js: server speaks protocol ${message.protocol}, not ${PROTOCOL}\n`);
          finish(1);
          return;
        }
        send({ type: 'join', protocol: PROTOCOL, name: args.name, count: args.count });
        return;
      }
      case 'welcome':
        joined = true;
        for (const id of message.robots || []) owned.add(id);
        return;
      case 'sensor': {
        // one demand per sensor message, answering its tick, even when nothing changed (section 8)
        if (!joined || !owned.has(message.robot)) return;
        // a failed robot (section 5) stands still; its demand is refused but still answers the tick
        const d = message.failed === true ? { speed: 0, turn: 0 } : wander(message, args.speed);
        send({ type: 'demand', robot: message.robot, tick: message.tick, speed_mps: d.speed, turn_rate_radps: d.turn });
        return;
      }
      case 'error':
        if (message.code === 'robot_failed') return; // expected while the robot is failed (section 5)
        process.stderr.write(`controller.js: server error ${message.code}: ${message.message}\n`);
        // a refused join claims nothing: this controller gives up rather than retrying
        if (message.fatal || !joined) finish(1);
        return;
      case 'end':
        ended = true;
        finish(0);
        return;
      default:
        return; // datagrams, or a message type of a newer MINOR: ignored
    }
  };

  const onLine = (bytes) => {
    // a "\r\n" terminator is accepted; empty lines are ignored (section 1)
    if (bytes.length > 0 && bytes[bytes.length - 1] === 0x0d) bytes = bytes.subarray(0, bytes.length - 1);
    if (bytes.length === 0) return;
    let message;
    try {
      message = JSON.parse(bytes.toString('utf8'));
    } catch (e) {
      process.stderr.write(`controller.js: malformed line from the server: ${e.message}\n`);
      return;
    }
    if (message === null || typeof message !== 'object' || Array.isArray(message) || typeof message.type !== 'string') return;
    handle(message);
  };

  socket.on('data', (chunk) => {
    buffer = buffer.length ? Buffer.concat([buffer, chunk]) : chunk;
    let start = 0;
    for (;;) {
      const newline = buffer.indexOf(0x0a, start);
      if (newline < 0) break;
      if (discarding) discarding = false;
      else onLine(buffer.subarray(start, newline));
      start = newline + 1;
    }
    buffer = buffer.subarray(start);
    if (buffer.length > MAX_LINE_BYTES + 1) { // over the limit: drop it up to its end
      buffer = Buffer.alloc(0);
      discarding = true;
    }
  });
  socket.on('error', (e) => {
    process.stderr.write(`controller.js: ${e.message}\n`);
  });
  socket.on('close', () => {
    if (!ended && exitCode !== 0) process.stderr.write('controller.js: connection closed\n');
    process.exit(ended ? 0 : exitCode);
  });
  const stop = () => {
    send({ type: 'bye' }); // a clean goodbye, as arena-controller does on a signal
    ended = true;
    finish(0);
  };
  process.on('SIGTERM', stop);
  process.on('SIGINT', stop);
}

module.exports = { PROTOCOL, MAX_LINE_BYTES, SONAR_BEAMS, SONAR_MAX_RANGE_M };
if (require.main === module) main();
