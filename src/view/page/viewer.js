// waggle's viewer: reads a recording (src/experiment/recording.h is the
// format's specification) and draws the swarm. The recording comes embedded
// in the page (waggle view --export) or over a WebSocket from `waggle view`.
// window.waggleViewer is the page's interface for scripts and tests.
"use strict";
(() => {
  const COLORS = {
    explore: "#4e79a7", to_block: "#f28e2b", waiting: "#b07aa1", carrying: "#59a14f",
    block: "#8c564b", nest: "#fff3c4", source: "#eeeeee", ghost: "#e4007c",
    integrated: "#2ca02c", stale: "#b8b8b8", discarded: "#9467bd", rejected: "#9467bd",
    lost: "#d62728", collided: "#ff7f0e", pending: "#1f77b4",
  };
  // Robot state codes (header "states") to the four colours drawn.
  const STATE_GROUP = { explore: "explore", to_block: "to_block", pickup_wait: "waiting", drop_wait: "waiting",
                        to_nest: "carrying", in_nest: "carrying" };
  const LEGEND = [
    ["explore", "exploring (random walk)"], ["to_block", "going to a believed block"],
    ["waiting", "waiting (pick-up or drop penalty)"], ["carrying", "carrying a block to the nest"],
    ["block", "block", "square"], ["ghost", "ghost: a block the chosen robot believes in where none is", "square"],
    ["integrated", "link: integrated into the receiver's beliefs", "line"],
    ["stale", "link: rejected as stale (older than what it knew)", "line"],
    ["discarded", "link: discarded by the receive draw, or rejected", "line"],
    ["lost", "link: lost by a channel stage", "line"], ["collided", "link: collided", "line"],
    ["pending", "link: in flight or not yet read", "line"],
  ];

  const $ = (id) => document.getElementById(id);
  const status = (text) => { $("status").textContent = text; };

  // ---- reading the format -------------------------------------------------
  class Reader {
    constructor(bytes, offset) { this.b = bytes; this.v = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength); this.at = offset || 0; }
    need(n) { if (this.at + n > this.b.length) throw new Error("recording: a frame ends early (byte " + this.at + ")"); }
    u8() { this.need(1); return this.b[this.at++]; }
    u16() { this.need(2); const x = this.v.getUint16(this.at, true); this.at += 2; return x; }
    u32() { this.need(4); const x = this.v.getUint32(this.at, true); this.at += 4; return x; }
    i32() { this.need(4); const x = this.v.getInt32(this.at, true); this.at += 4; return x; }
    f32() { this.need(4); const x = this.v.getFloat32(this.at, true); this.at += 4; return x; }
    i64() { this.need(8); const x = Number(this.v.getBigInt64(this.at, true)); this.at += 8; return x; }
    u64() { this.need(8); const x = Number(this.v.getBigUint64(this.at, true)); this.at += 8; return x; }
    bytes(n) { this.need(n); const s = this.b.subarray(this.at, this.at + n); this.at += n; return s; }
    varint() { let v = 0, mul = 1; for (let i = 0; i < 10; ++i) { const b = this.u8(); v += (b & 0x7f) * mul; if (!(b & 0x80)) return v; mul *= 128; } throw new Error("recording: a bad varint"); }
  }

  async function inflate(bytes) {
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }

  function bitsFor(p) { return p <= 1 ? 0 : p <= 2 ? 1 : p <= 4 ? 2 : p <= 16 ? 4 : 8; }

  // A tick payload's broadcasts, from `r` positioned at them.
  function readBroadcasts(r, robots) {
    const n = r.u32();
    const out = [];
    for (let i = 0; i < n; ++i) {
      const sender = r.u32(), sentNs = r.i64(), len = r.u8();
      const bytes = r.bytes(len);
      const travelling = r.u32();
      const nl = r.u32();
      const receivers = new Uint32Array(nl), verdicts = new Uint8Array(nl);
      if (nl > 0) {
        const form = r.u8();
        if (form === 0) {
          const mask = r.bytes((robots + 7) >> 3);
          let k = 0;
          for (let id = 0; id < robots; ++id) if ((mask[id >> 3] >> (id & 7)) & 1) receivers[k++] = id;
        } else {
          let id = 0;
          for (let k = 0; k < nl; ++k) { id += r.varint(); receivers[k] = id; }
        }
        const p = r.u8();
        const palette = [];
        for (let k = 0; k < p; ++k) { palette.push(r.u8()); r.u8(); }
        const bits = bitsFor(p);
        const packed = r.bytes((nl * bits + 7) >> 3);
        for (let k = 0; k < nl; ++k) {
          let idx = 0;
          if (bits) { const bit = k * bits; idx = (packed[bit >> 3] >> (bit & 7)) & ((1 << bits) - 1); }
          verdicts[k] = palette[idx];
        }
      }
      out.push({ sender, sentNs, bytes, travelling, receivers, verdicts });
    }
    return out;
  }

  // Parses a recording as its bytes arrive (whole, or chunk by chunk from a
  // live run): push() reads every complete frame and returns how many tick
  // frames it added.
  class Stream {
    constructor() { this.pending = new Uint8Array(0); this.rec = null; }
    async push(chunk) {
      const c = new Uint8Array(chunk);
      if (this.pending.length === 0) this.pending = c;
      else { const b = new Uint8Array(this.pending.length + c.length); b.set(this.pending); b.set(c, this.pending.length); this.pending = b; }
      const bytes = this.pending;
      let at = 0;
      if (!this.rec) {
        if (bytes.length < 16) return 0;
        const magic = String.fromCharCode(...bytes.subarray(0, 8));
        if (magic !== "WAGGLREC") throw new Error("not a waggle recording");
        const head = new Reader(bytes, 8);
        const version = head.u32();
        if (version !== 1) throw new Error("recording format version " + version + "; this viewer reads version 1");
        const hlen = head.u32();
        if (bytes.length < 16 + hlen) return 0;
        const header = JSON.parse(new TextDecoder().decode(bytes.subarray(16, 16 + hlen)));
        this.rec = { header, ticks: [], beliefs: [], samples: [], end: null };
        at = 16 + hlen;
      }
      const rec = this.rec;
      const before = rec.ticks.length;
      while (at + 5 <= bytes.length) {
        const fr = new Reader(bytes, at);
        const len = fr.u32(), type = fr.u8();
        if (at + 5 + len > bytes.length) break;  // the rest comes later
        let payload = bytes.subarray(at + 5, at + 5 + len);
        const base = type & 0x7f;
        const compressed = type & 0x80 ? payload.slice(4) : null;
        if (compressed) payload = await inflate(compressed);
        const r = new Reader(payload, 0);
        if (base === 1) {
          const f = { tick: r.i64(), blocks: r.u64(), inaccuracies: r.u64() };
          const n = r.u32();
          f.x = new Float32Array(n); f.y = new Float32Array(n); f.h = new Float32Array(n);
          f.state = new Uint8Array(n); f.carry = new Uint8Array(n);
          for (let i = 0; i < n; ++i) { f.x[i] = r.f32(); f.y[i] = r.f32(); f.h[i] = r.f32(); f.state[i] = r.u8(); f.carry[i] = r.u8(); }
          const nb = r.u16();
          f.blockCells = new Int32Array(nb);
          for (let i = 0; i < nb; ++i) f.blockCells[i] = r.i32();
          // Broadcasts are decoded when drawn; the payload stays compressed in memory.
          f.compressed = compressed;
          f.raw = compressed ? null : payload.slice();
          f.broadcastsAt = r.at;
          f.broadcastCount = new DataView(payload.buffer, payload.byteOffset + r.at, 4).getUint32(0, true);
          rec.ticks.push(f);
        } else if (base === 2) {
          const f = { tick: r.i64(), robot: r.u32(), keyframe: r.u8() === 1 };
          const n = r.u32();
          f.cell = new Uint32Array(n); f.state = new Uint8Array(n); f.block = new Uint8Array(n); f.tau = new Float32Array(n);
          for (let i = 0; i < n; ++i) { f.cell[i] = r.u32(); f.state[i] = r.u8(); f.block[i] = r.u8(); f.tau[i] = r.f32(); }
          rec.beliefs.push(f);
        } else if (base === 3) {
          const f = { tick: r.i64(), values: [] };
          const n = r.u32();
          for (let i = 0; i < n; ++i) f.values.push(r.u64());
          rec.samples.push(f);
        } else if (base === 4) {
          rec.end = { blocks: r.u64(), inaccuracies: r.u64(), ticks: r.i64() };
        } else {
          throw new Error("recording: unknown frame type " + type);
        }
        at += 5 + len;
      }
      this.pending = at >= bytes.length ? new Uint8Array(0) : bytes.slice(at);
      return rec.ticks.length - before;
    }
  }

  async function parseRecording(buf) {
    const s = new Stream();
    await s.push(buf);
    if (!s.rec) throw new Error("recording: cut short inside the header");
    if (s.pending.length) throw new Error("recording: cut short inside a frame");
    return s.rec;
  }

  // ---- the viewer ---------------------------------------------------------
  const view = { rec: null, frame: 0, playing: false, speed: 1, cache: new Map(), drawn: { robots: 0, links: 0, broadcasts: 0 } };

  async function broadcastsOf(i) {
    if (view.cache.has(i)) return view.cache.get(i);
    const f = view.rec.ticks[i];
    const payload = f.raw || await inflate(f.compressed);
    const list = readBroadcasts(new Reader(payload, f.broadcastsAt), view.rec.header.robots.count);
    view.cache.set(i, list);
    if (view.cache.size > 64) view.cache.delete(view.cache.keys().next().value);
    return list;
  }

  // The chosen robot's beliefs at frame i: Map cell -> {state, block, tau}.
  function beliefsAt(i) {
    const rec = view.rec;
    if (!rec.beliefs.length) return null;
    const tick = rec.ticks[i].tick;
    let k = -1;
    for (let j = 0; j < rec.beliefs.length && rec.beliefs[j].tick <= tick; ++j) if (rec.beliefs[j].keyframe) k = j;
    if (k < 0) return null;
    const cells = new Map();
    const keep = 1 - rec.header.memory.rho;
    for (let j = k; j < rec.beliefs.length && rec.beliefs[j].tick <= tick; ++j) {
      const f = rec.beliefs[j];
      if (f.keyframe) cells.clear();
      for (let c = 0; c < f.cell.length; ++c) {
        if (f.state[c] === 0) cells.delete(f.cell[c]);
        else cells.set(f.cell[c], { state: f.state[c], block: f.block[c], tau0: f.tau[c], tick: f.tick });
      }
    }
    for (const v of cells.values()) v.tau = v.tau0 * Math.pow(keep, tick - v.tick);
    return cells;
  }

  function verdictColor(code) {
    const names = view.rec.header.verdicts;
    if (code >= view.rec.header.verdict_lost_base) return COLORS.lost;
    const name = names[code];
    if (name === "integrated" || name === "stale" || name === "pending" || name === "collided" || name === "discarded") return COLORS[name];
    return COLORS.rejected;
  }

  async function draw() {
    const rec = view.rec, h = rec.header, a = h.arena;
    const f = rec.ticks[view.frame];
    const cv = $("arena"), g = cv.getContext("2d");
    const W = cv.width, scale = W / a.width_m;
    const H = Math.round(a.height_m * scale);
    if (cv.height !== H) cv.height = H;
    const X = (x) => x * scale, Y = (y) => H - y * scale;  // y up
    g.clearRect(0, 0, W, H);
    g.fillStyle = COLORS.source;
    const s = a.source;
    if (a.distribution === "single_source" || a.distribution === "two_sources") g.fillRect(X(s.x0_m), Y(s.y1_m), (s.x1_m - s.x0_m) * scale, (s.y1_m - s.y0_m) * scale);
    g.fillStyle = COLORS.nest;
    const n = a.nest;
    g.fillRect(X(n.x_m - n.width_m / 2), Y(n.y_m + n.height_m / 2), n.width_m * scale, n.height_m * scale);
    const cell = a.cell_m * scale;
    if ($("show-grid").checked && cell >= 4) {
      g.strokeStyle = "#f0f0f0"; g.lineWidth = 1; g.beginPath();
      for (let cx = 0; cx <= a.cols; ++cx) { g.moveTo(cx * cell, 0); g.lineTo(cx * cell, H); }
      for (let cy = 0; cy <= a.rows; ++cy) { g.moveTo(0, H - cy * cell); g.lineTo(W, H - cy * cell); }
      g.stroke();
    }
    const truth = new Set();
    g.fillStyle = COLORS.block;
    for (const c of f.blockCells) {
      if (c < 0) continue;
      truth.add(c);
      g.fillRect((c % a.cols) * cell + 0.5, H - (Math.floor(c / a.cols) + 1) * cell + 0.5, cell - 1, cell - 1);
    }
    // The chosen robot's beliefs: tau as shade, believed blocks where none is as ghosts.
    view.beliefs = null;
    if ($("show-beliefs").checked) {
      const b = beliefsAt(view.frame);
      view.beliefs = b;
      if (b) {
        for (const [c, v] of b) {
          const x = (c % a.cols) * cell, y = H - (Math.floor(c / a.cols) + 1) * cell;
          if (v.state === 2) {
            g.fillStyle = `rgba(228,0,124,${0.15 + 0.5 * v.tau})`;
            g.fillRect(x, y, cell, cell);
            if (!truth.has(c)) { g.strokeStyle = COLORS.ghost; g.lineWidth = 2; g.strokeRect(x + 1, y + 1, cell - 2, cell - 2); }
          } else {
            g.fillStyle = `rgba(31,119,180,${0.08 + 0.3 * v.tau})`;
            g.fillRect(x, y, cell, cell);
          }
        }
      }
    }
    // Broadcasts sent in the tick this frame ends.
    view.drawn.links = 0;
    view.drawn.broadcasts = 0;
    view.verdictCounts = {};
    if ($("show-links").checked && f.broadcastCount > 0) {
      const list = await broadcastsOf(view.frame);
      if (rec.ticks[view.frame] !== f) return;  // seeked meanwhile
      g.lineWidth = 1;
      const showRange = $("show-range").checked;
      for (const bc of list) {
        const sx = X(f.x[bc.sender]), sy = Y(f.y[bc.sender]);
        if (showRange) { g.strokeStyle = "rgba(31,119,180,0.25)"; g.beginPath(); g.arc(sx, sy, h.channel.range_m * scale, 0, 2 * Math.PI); g.stroke(); }
        for (let k = 0; k < bc.receivers.length; ++k) {
          const r = bc.receivers[k], code = bc.verdicts[k];
          g.strokeStyle = verdictColor(code);
          g.globalAlpha = code === 2 ? 0.25 : code >= h.verdict_lost_base ? 0.35 : 0.8;
          g.beginPath(); g.moveTo(sx, sy); g.lineTo(X(f.x[r]), Y(f.y[r])); g.stroke();
          const name = code >= h.verdict_lost_base ? "lost:" + h.stages[code - h.verdict_lost_base] : h.verdicts[code];
          view.verdictCounts[name] = (view.verdictCounts[name] || 0) + 1;
          ++view.drawn.links;
        }
        ++view.drawn.broadcasts;
      }
      g.globalAlpha = 1;
    }
    const rad = Math.max(2, h.robots.radius_m * scale);
    for (let i = 0; i < f.x.length; ++i) {
      const x = X(f.x[i]), y = Y(f.y[i]);
      g.fillStyle = COLORS[STATE_GROUP[h.states[f.state[i]]]];
      g.beginPath(); g.arc(x, y, rad, 0, 2 * Math.PI); g.fill();
      g.strokeStyle = "#222"; g.lineWidth = 1;
      g.beginPath(); g.moveTo(x, y); g.lineTo(x + rad * Math.cos(f.h[i]), y - rad * Math.sin(f.h[i])); g.stroke();
      if (f.carry[i]) { g.fillStyle = COLORS.block; g.fillRect(x - rad / 2, y - rad / 2, rad, rad); }
      if (i === h.belief_robot) { g.strokeStyle = COLORS.ghost; g.lineWidth = 2; g.beginPath(); g.arc(x, y, rad + 3, 0, 2 * Math.PI); g.stroke(); }
    }
    view.drawn.robots = f.x.length;
    drawChart();
    readout(f);
  }

  function drawChart() {
    const rec = view.rec, cv = $("chart"), g = cv.getContext("2d");
    const W = cv.width, H = cv.height, pad = 34;
    g.clearRect(0, 0, W, H);
    const last = rec.ticks[rec.ticks.length - 1];
    const maxT = Math.max(1, last.tick), maxB = Math.max(1, last.blocks), maxI = Math.max(1, last.inaccuracies);
    const X = (t) => pad + (W - 2 * pad) * t / maxT;
    const line = (key, max, color) => {
      g.strokeStyle = color; g.lineWidth = 1.5; g.beginPath();
      rec.ticks.forEach((f, i) => { const y = H - pad + (2 * pad - H) * f[key] / max; i ? g.lineTo(X(f.tick), y) : g.moveTo(X(f.tick), y); });
      g.stroke();
    };
    line("blocks", maxB, "#2d3e50");
    line("inaccuracies", maxI, "#d62728");
    g.fillStyle = "#222"; g.font = "11px system-ui";
    g.fillText("B (blocks), max " + maxB, pad, 14);
    g.fillStyle = "#d62728";
    g.fillText("I (inaccuracies), max " + maxI, W / 2, 14);
    g.fillStyle = "#666";
    g.fillText("tick " + maxT, W - pad - 40, H - 8);
    const x = X(rec.ticks[view.frame].tick);
    g.strokeStyle = "#888"; g.beginPath(); g.moveTo(x, pad / 2); g.lineTo(x, H - pad); g.stroke();
  }

  function readout(f) {
    const rows = [["tick", f.tick], ["blocks B", f.blocks], ["inaccuracies I", f.inaccuracies],
                  ["broadcasts this tick", f.broadcastCount], ["links drawn", view.drawn.links]];
    for (const [k, v] of Object.entries(view.verdictCounts || {})) rows.push(["  " + k, v]);
    const rec = view.rec;
    let sample = null;
    for (const s of rec.samples) if (s.tick <= f.tick) sample = s;
    if (sample) {
      rows.push(["last sample (tick " + sample.tick + ")", ""]);
      rec.header.series_fields.forEach((name, i) => rows.push(["  " + name, sample.values[i]]));
    }
    $("readout").innerHTML = rows.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join("");
    $("tick").textContent = "tick " + f.tick + " / " + rec.ticks[rec.ticks.length - 1].tick;
    $("seek").value = view.frame;
  }

  function legend() {
    $("legend").innerHTML = LEGEND.map(([k, text, shape]) =>
      `<span class="swatch ${shape || ""}" style="background:${COLORS[k]}"></span><span>${text}</span>`).join("");
  }

  let drawing = null, redraw = false;
  function requestDraw() {
    if (drawing) { redraw = true; return drawing; }
    drawing = draw().catch((e) => status("error: " + e.message)).finally(() => {
      drawing = null;
      if (redraw) { redraw = false; requestDraw(); }
    });
    return drawing;
  }

  function seekFrame(i) {
    view.frame = Math.max(0, Math.min(view.rec.ticks.length - 1, i));
    return requestDraw();
  }

  // Play: frames advance at `speed` x the simulated time (tick_ms per tick).
  let lastTime = 0, carry = 0;
  function loop(now) {
    if (view.playing) {
      const h = view.rec.header;
      const dt = lastTime ? now - lastTime : 0;
      carry += dt * view.speed / (h.tick_ms * h.record_every);
      const steps = Math.floor(carry);
      if (steps > 0) {
        carry -= steps;
        if (view.frame + 1 >= view.rec.ticks.length) { view.playing = false; $("play").textContent = "play"; }
        else seekFrame(view.frame + steps);
      }
    }
    lastTime = now;
    requestAnimationFrame(loop);
  }

  function wire() {
    $("play").onclick = () => { view.playing = !view.playing; carry = 0; $("play").textContent = view.playing ? "pause" : "play"; };
    $("step").onclick = () => seekFrame(view.frame + 1);
    $("back").onclick = () => seekFrame(view.frame - 1);
    $("speed").onchange = (e) => { view.speed = Number(e.target.value); };
    $("seek").oninput = (e) => seekFrame(Number(e.target.value));
    for (const id of ["show-links", "show-range", "show-beliefs", "show-grid"]) $(id).onchange = () => requestDraw();
    document.addEventListener("keydown", (e) => {
      if (e.key === " ") { e.preventDefault(); $("play").click(); }
      if (e.key === "ArrowRight") seekFrame(view.frame + 1);
      if (e.key === "ArrowLeft") seekFrame(view.frame - 1);
    });
    legend();
    requestAnimationFrame(loop);
  }

  function titles() {
    const h = view.rec.header;
    $("title").textContent = `${h.controller}, ${h.robots.count} robots, ${h.ticks} ticks of ${h.tick_ms} ms, channel ${h.channel.spec}, seed ${h.seed}`;
    $("belief-robot").textContent = h.belief_robot >= 0 ? h.belief_robot : "(none recorded)";
    $("seek").max = view.rec.ticks.length - 1;
  }

  async function start(buf) {
    view.rec = await parseRecording(buf);
    titles();
    const h = view.rec.header;
    status(view.rec.ticks.length + " frames, every " + h.record_every + " ticks" + (view.rec.end ? "" : " (no end frame)"));
    await seekFrame(0);
  }

  // A live run: frames arrive as it runs; the view follows the newest unless
  // the user seeks back. Play, step and speed go to the run (POST /control).
  const control = (cmd) => fetch("/control", { method: "POST", body: cmd }).catch(() => {});
  async function startLive(ws) {
    view.live = true;
    view.follow = true;
    const stream = new Stream();
    let queue = Promise.resolve();
    $("play").textContent = "pause";
    view.livePaused = false;
    $("play").onclick = () => { view.livePaused = !view.livePaused; control(view.livePaused ? "pause" : "resume"); $("play").textContent = view.livePaused ? "resume" : "pause"; };
    $("step").onclick = () => { if (view.livePaused) control("step"); else seekFrame(view.frame + 1); };
    $("speed").onchange = (e) => control("speed=" + e.target.value);
    $("seek").oninput = (e) => { view.follow = Number(e.target.value) >= view.rec.ticks.length - 1; seekFrame(Number(e.target.value)); };
    let first = true;
    return new Promise((resolve, reject) => {
      ws.onmessage = (e) => {
        if (typeof e.data === "string") {
          const m = JSON.parse(e.data);
          if (m.done) queue = queue.then(() => { status("live run ended: " + view.rec.ticks.length + " frames"); ws.close(); });
          return;
        }
        queue = queue.then(async () => {
          const added = await stream.push(e.data);
          if (!stream.rec) return;
          view.rec = stream.rec;
          if (first && view.rec.ticks.length) { first = false; titles(); resolve(); }
          if (added) {
            $("seek").max = view.rec.ticks.length - 1;
            status("live: tick " + view.rec.ticks[view.rec.ticks.length - 1].tick + " of " + view.rec.header.ticks);
            if (view.follow) await seekFrame(view.rec.ticks.length - 1);
          }
        }).catch(reject);
      };
      ws.onclose = () => { if (first) reject(new Error("the live run closed before its first frame")); };
    });
  }

  async function load() {
    const el = $("waggle-recording");
    const text = el ? el.textContent.trim() : "";
    if (text && !text.startsWith("/*")) {
      const bin = atob(text);
      const bytes = new Uint8Array(bin.length);
      for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
      return bytes.buffer;
    }
    const chunks = [];
    const ws = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws");
    ws.binaryType = "arraybuffer";
    return new Promise((resolve, reject) => {
      ws.onmessage = (e) => {
        if (typeof e.data === "string") {
          const m = JSON.parse(e.data);
          if (m.live) { resolve({ live: ws }); return; }
          if (m.done) { ws.close(); resolve(new Blob(chunks).arrayBuffer()); }
          if (m.error) reject(new Error(m.error));
          if (m.progress) status("loading… " + Math.round(100 * m.progress) + "%");
        } else {
          chunks.push(e.data);
        }
      };
      ws.onerror = () => reject(new Error("the connection to waggle view failed"));
    });
  }

  const ready = (async () => {
    wire();
    const got = await load();
    if (got && got.live) await startLive(got.live);
    else await start(got);
  })().catch((e) => { status("error: " + e.message); throw e; });

  window.waggleViewer = {
    ready,
    frames: () => view.rec.ticks.length,
    live: () => !!view.live,
    newestTick: () => view.rec.ticks[view.rec.ticks.length - 1].tick,
    header: () => view.rec.header,
    seekTick: async (t) => {
      const i = view.rec.ticks.findIndex((f) => f.tick >= t);
      await seekFrame(i < 0 ? view.rec.ticks.length - 1 : i);
      await drawing;
      return view.rec.ticks[view.frame].tick;
    },
    state: () => {
      const f = view.rec.ticks[view.frame];
      return { tick: f.tick, blocks: f.blocks, inaccuracies: f.inaccuracies, robotsDrawn: view.drawn.robots,
               broadcastsDrawn: view.drawn.broadcasts, linksDrawn: view.drawn.links, verdicts: view.verdictCounts };
    },
    belief: (cell) => {
      if (!view.beliefs) return null;
      const v = view.beliefs.get(cell);
      return v ? { state: v.state, block: v.block, tau: v.tau } : { state: 0, block: 0, tau: 0 };
    },
  };
})();
