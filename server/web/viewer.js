// Arena's browser viewer (docs/viewer.md): the map once, then frames over a WebSocket, drawn
// on a canvas with pan and zoom. Plain JavaScript, no build step, nothing from the network but
// the server that served the page. window.arena holds what the page knows and what it drew,
// for people and for tests.
"use strict";

(function () {
  const canvas = document.getElementById("view");
  const ctx = canvas.getContext("2d");
  const $ = (id) => document.getElementById(id);
  const FLAG_LOADED = 1, FLAG_STALLED = 2, FLAG_BROKEN = 4;

  const arena = {
    map: null, frame: null, detail: null, selected: -1, connected: false, ended: null, errors: [],
    view: { scale: 1, ox: 0, oy: 0 }, drawn: null, socket: null,
  };
  window.arena = arena;

  // world metres -> canvas CSS pixels, y up in the world and down on the screen
  arena.worldToScreen = function (x, y) {
    const g = arena.map.grid, v = arena.view;
    const top = g.origin_m[1] + g.height * g.resolution_m;
    return [v.ox + v.scale * (x - g.origin_m[0]), v.oy + v.scale * (top - y)];
  };
  arena.screenToWorld = function (sx, sy) {
    const g = arena.map.grid, v = arena.view;
    const top = g.origin_m[1] + g.height * g.resolution_m;
    return [g.origin_m[0] + (sx - v.ox) / v.scale, top - (sy - v.oy) / v.scale];
  };
  // the colour drawn at a world point, [r, g, b]
  arena.pixel = function (x, y) {
    const [sx, sy] = arena.worldToScreen(x, y), dpr = window.devicePixelRatio || 1;
    const d = ctx.getImageData(Math.round(sx * dpr), Math.round(sy * dpr), 1, 1).data;
    return [d[0], d[1], d[2]];
  };
  arena.send = function (command) {
    if (arena.socket && arena.socket.readyState === WebSocket.OPEN) arena.socket.send(JSON.stringify(command));
  };

  // the grid, drawn once one pixel per cell: occupied grey, free black (as the PNG pictures)
  let gridImage = null;
  function makeGridImage(g) {
    const img = document.createElement("canvas");
    img.width = g.width;
    img.height = g.height;
    const c = img.getContext("2d"), data = c.createImageData(g.width, g.height);
    let cell = 0, value = 0;
    for (const run of g.runs) {
      for (let k = 0; k < run; ++k, ++cell) {
        const cx = cell % g.width, cy = Math.floor(cell / g.width);
        const p = 4 * ((g.height - 1 - cy) * g.width + cx), level = value ? 150 : 0;
        data.data[p] = data.data[p + 1] = data.data[p + 2] = level;
        data.data[p + 3] = 255;
      }
      value ^= 1;
    }
    c.putImageData(data, 0, 0);
    return img;
  }

  function fit() {
    if (!arena.map) return;
    const g = arena.map.grid, w = canvas.clientWidth, h = canvas.clientHeight;
    const wm = g.width * g.resolution_m, hm = g.height * g.resolution_m;
    const scale = Math.min(w / wm, h / hm);
    arena.view = { scale, ox: (w - scale * wm) / 2, oy: (h - scale * hm) / 2 };
    draw();
  }

  function resize() {
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.max(1, Math.round(canvas.clientWidth * dpr));
    canvas.height = Math.max(1, Math.round(canvas.clientHeight * dpr));
    draw();
  }

  function zoneColour(zone) {
    if (zone.name === arena.map.home_zone) return "rgb(60,200,60)";
    if (zone.name === arena.map.goal_zone) return "rgb(230,80,60)";
    return "rgb(90,120,230)";
  }

  function line(x0, y0, x1, y1) {
    const a = arena.worldToScreen(x0, y0), b = arena.worldToScreen(x1, y1);
    ctx.moveTo(a[0], a[1]);
    ctx.lineTo(b[0], b[1]);
  }

  function draw() {
    const dpr = window.devicePixelRatio || 1;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#000";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    if (!arena.map) return;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    const m = arena.map, g = m.grid, v = arena.view, f = arena.frame;
    // map and zones
    ctx.imageSmoothingEnabled = false;
    const tl = arena.worldToScreen(g.origin_m[0], g.origin_m[1] + g.height * g.resolution_m);
    ctx.drawImage(gridImage, tl[0], tl[1], v.scale * g.width * g.resolution_m, v.scale * g.height * g.resolution_m);
    const detail = arena.detail && arena.detail.robot === arena.selected ? arena.detail : null;
    m.zones.forEach((z, i) => {
      const a = arena.worldToScreen(z.rect[0], z.rect[3]), b = arena.worldToScreen(z.rect[2], z.rect[1]);
      if (detail && detail.regions && detail.regions[i]) {
        ctx.fillStyle = "rgba(255,255,120,0.18)";  // this region detector fires
        ctx.fillRect(a[0], a[1], b[0] - a[0], b[1] - a[1]);
      }
      ctx.strokeStyle = zoneColour(z);
      ctx.lineWidth = 2;
      ctx.strokeRect(a[0], a[1], b[0] - a[0], b[1] - a[1]);
    });
    if (f) drawFrame(f, m, detail);
    // the zones' names last, over a black halo, so that no crumb or robot hides them
    ctx.font = "12px sans-serif";
    ctx.lineWidth = 3;
    ctx.strokeStyle = "#000";
    for (const z of m.zones) {
      const a = arena.worldToScreen(z.rect[0], z.rect[1]);
      ctx.strokeText(z.name, a[0] + 4, a[1] - 4);
      ctx.fillStyle = zoneColour(z);
      ctx.fillText(z.name, a[0] + 4, a[1] - 4);
    }
  }

  // the crumbs, the selected robot's beams, the position estimates and the robots of frame f
  function drawFrame(f, m, detail) {
    // crumbs: short light dashes along the heading they were dropped with
    ctx.strokeStyle = "rgb(210,210,210)";
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (const [x, y, h] of f.crumbs) line(x - 0.25 * Math.cos(h), y - 0.25 * Math.sin(h), x + 0.25 * Math.cos(h), y + 0.25 * Math.sin(h));
    ctx.stroke();
    // the selected robot's beams
    const rays = { sonar: [], laser: [] };
    if (detail && f.robots[arena.selected]) {
      const [x, y, a] = f.robots[arena.selected];
      if (detail.sonar_m) {
        ctx.strokeStyle = "rgb(80,150,255)";
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        detail.sonar_m.forEach((r, b) => {
          const t = a + m.sonar_angles_rad[b];
          line(x, y, x + r * Math.cos(t), y + r * Math.sin(t));
          rays.sonar.push([x + r * Math.cos(t), y + r * Math.sin(t)]);
        });
        ctx.stroke();
      }
      if (detail.laser_m) {
        const lg = m.laser_geometry;
        ctx.strokeStyle = "rgba(220,60,60,0.6)";
        ctx.lineWidth = 1;
        ctx.beginPath();
        for (let b = 0; b < detail.laser_m.length; b += 2) {
          const t = a + lg.first_rad + b * lg.step_rad, r = detail.laser_m[b];
          line(x, y, x + r * Math.cos(t), y + r * Math.sin(t));
          rays.laser.push([x + r * Math.cos(t), y + r * Math.sin(t)]);
        }
        ctx.stroke();
      }
    }
    // the estimates, under the robots: magenta rings where the position sensors put them
    ctx.strokeStyle = "rgba(255,0,255,0.8)";
    ctx.lineWidth = 1;
    for (const r of f.robots) {
      const e = arena.worldToScreen(r[3], r[4]);
      ctx.beginPath();
      ctx.arc(e[0], e[1], Math.max(2, 0.15 * arena.view.scale), 0, 2 * Math.PI);
      ctx.stroke();
    }
    // robots: squares with a heading line; yellow loaded, grey broken, red outline when stalled
    const half = 0.5 * m.footprint_m, drawn = [];
    f.robots.forEach((r, i) => {
      const [x, y, a, , , , flags] = r;
      const c = Math.cos(a), s = Math.sin(a);
      ctx.fillStyle = flags & FLAG_BROKEN ? "rgb(120,120,120)" : flags & FLAG_LOADED ? "rgb(250,210,40)" : "rgb(40,180,230)";
      ctx.strokeStyle = flags & FLAG_STALLED ? "rgb(255,60,60)" : i === arena.selected ? "rgb(255,0,255)" : "#fff";
      ctx.lineWidth = i === arena.selected || flags & FLAG_STALLED ? 2 : 1;
      ctx.beginPath();
      for (const [u, w] of [[1, 1], [-1, 1], [-1, -1], [1, -1]]) {
        const p = arena.worldToScreen(x + half * (u * c - w * s), y + half * (u * s + w * c));
        ctx.lineTo(p[0], p[1]);
      }
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
      ctx.strokeStyle = "#fff";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      line(x, y, x + 1.6 * half * c, y + 1.6 * half * s);
      ctx.stroke();
      drawn.push([x, y, a]);
    });
    arena.drawn = { tick: f.tick, robots: drawn, rays, selected: arena.selected };
  }

  function text(id, value) { $(id).textContent = value; }

  function showFrame() {
    const f = arena.frame;
    text("clock", `t = ${f.time_s.toFixed(1)} s (tick ${f.tick})`);
    text("task", `deliveries ${f.deliveries} · first goal ${f.first_goal_s === null ? "–" : f.first_goal_s.toFixed(1) + " s"}`);
    if (!arena.ended) text("state", f.status.paused ? "paused" : arena.map.replay ? "replay" : "live");
    $("pause").textContent = f.status.paused ? "play" : "pause";
    if (arena.map.replay && !sliding) {
      $("slider").value = f.tick;
      text("slider-time", `${f.time_s.toFixed(1)} s`);
    }
    showDetail();
    draw();
  }

  function row(table, name, value) {
    const tr = table.insertRow();
    tr.insertCell().textContent = name;
    tr.insertCell().textContent = value;
  }

  function showDetail() {
    const i = arena.selected, f = arena.frame;
    $("detail").hidden = i < 0 || !f;
    if (i < 0 || !f || !f.robots[i]) return;
    const [x, y, a, ex, ey, eh, flags, deliveries] = f.robots[i];
    const d = arena.detail && arena.detail.robot === i ? arena.detail : {};
    text("d-title", `robot ${i}`);
    const t = $("d-table");
    t.innerHTML = "";
    row(t, "controller", d.controller || (arena.map.replay ? "(not recorded)" : "(none)"));
    row(t, "pose", `${x.toFixed(2)}, ${y.toFixed(2)}, ${(a * 180 / Math.PI).toFixed(0)}°`);
    row(t, "estimate", `${ex.toFixed(2)}, ${ey.toFixed(2)}, ${(eh * 180 / Math.PI).toFixed(0)}°`);
    row(t, "flags", [flags & FLAG_LOADED ? "loaded" : "", flags & FLAG_STALLED ? "stalled" : "", flags & FLAG_BROKEN ? "broken" : ""].filter(Boolean).join(" ") || "–");
    row(t, "deliveries", deliveries);
    if (d.regions) row(t, "regions", arena.map.zones.filter((z, k) => d.regions[k]).map((z) => z.name).join(" ") || "–");
    const sonar = $("d-sonar");
    sonar.innerHTML = "";
    (d.sonar_m || []).forEach((r, b) => {
      const li = document.createElement("li");
      li.textContent = `${(arena.map.sonar_angles_rad[b] * 180 / Math.PI).toFixed(0)}°: ${r.toFixed(2)}`;
      sonar.appendChild(li);
    });
    const rep = $("d-report");
    rep.innerHTML = "";
    for (const [name, value] of Object.entries(d.report || {})) row(rep, name, Number(value).toPrecision(3));
  }

  function onMap(m) {
    arena.map = m;
    gridImage = makeGridImage(m.grid);
    text("world", m.world);
    $("controls").hidden = !m.control;
    if (m.replay) {
      $("replay").hidden = false;
      $("slider").min = m.replay.first_tick;
      $("slider").max = m.replay.last_tick;
    }
    resize();
    fit();
  }

  function connect() {
    const socket = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
    arena.socket = socket;
    socket.onopen = () => { arena.connected = true; };
    socket.onmessage = (event) => {
      const msg = JSON.parse(event.data);
      if (msg.type === "map") onMap(msg);
      else if (msg.type === "frame") { arena.frame = msg; showFrame(); }
      else if (msg.type === "detail") { arena.detail = msg; showDetail(); draw(); }
      else if (msg.type === "end") { arena.ended = msg.reason; text("state", `ended: ${msg.reason}`); $("state").classList.add("ended"); }
      else if (msg.type === "error") arena.errors.push(msg.message);
    };
    socket.onclose = () => {
      arena.connected = false;
      if (!arena.ended) { text("state", "disconnected"); $("state").classList.add("ended"); }
    };
  }

  // pan by dragging, zoom with the wheel around the pointer, click a robot to select it
  let dragFrom = null, moved = false, sliding = false;
  const at = (e) => { const r = canvas.getBoundingClientRect(); return [e.clientX - r.left, e.clientY - r.top]; };
  canvas.addEventListener("mousedown", (e) => { dragFrom = at(e); moved = false; });
  window.addEventListener("mouseup", () => { dragFrom = null; });
  canvas.addEventListener("mousemove", (e) => {
    if (!dragFrom) return;
    const [px, py] = at(e), dx = px - dragFrom[0], dy = py - dragFrom[1];
    if (Math.abs(dx) + Math.abs(dy) > 3) moved = true;
    if (!moved) return;
    arena.view.ox += dx;
    arena.view.oy += dy;
    dragFrom = [px, py];
    draw();
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    const k = Math.exp(-e.deltaY * 0.0015), v = arena.view, [px, py] = at(e);
    v.ox = px - k * (px - v.ox);
    v.oy = py - k * (py - v.oy);
    v.scale *= k;
    draw();
  }, { passive: false });
  canvas.addEventListener("click", (e) => {
    if (moved || !arena.map || !arena.frame) return;
    const [sx, sy] = at(e), [wx, wy] = arena.screenToWorld(sx, sy);
    let best = -1, bestDist = Math.max(arena.map.footprint_m, 6 / arena.view.scale);
    arena.frame.robots.forEach((r, i) => {
      const d = Math.hypot(r[0] - wx, r[1] - wy);
      if (d < bestDist) { best = i; bestDist = d; }
    });
    arena.selected = best;
    arena.detail = null;
    arena.send({ select: best });
    showDetail();
    draw();
  });
  $("fit").addEventListener("click", fit);
  $("pause").addEventListener("click", () => arena.send({ pause: !(arena.frame && arena.frame.status.paused) }));
  $("speed").addEventListener("change", (e) => arena.send({ speed: Number(e.target.value) }));
  $("slider").addEventListener("input", (e) => { sliding = true; arena.send({ seek: Number(e.target.value) }); });
  $("slider").addEventListener("change", () => { sliding = false; });
  window.addEventListener("resize", () => { resize(); fit(); });
  connect();
})();
