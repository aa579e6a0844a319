// waggle's viewer: reads a recording (src/experiment/recording.h is the
// format's specification) and draws the swarm. The recording comes embedded
// in the page (waggle view --export) or over a WebSocket from `waggle view`.
// window.waggleViewer is the page's interface for scripts and tests.
// One file on purpose, over 400 lines: the page embeds it as it is (no
// bundler, no module loader), so an exported page opens offline from one file.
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
          // Set bits in order, a byte at a time (most bytes of a large swarm's mask are 0).
          let k = 0;
          for (let j = 0; j < mask.length && k < nl; ++j) {
            let m = mask[j];
            while (m !== 0) {
              const low = m & -m;
              receivers[k++] = (j << 3) + (31 - Math.clz32(low));
              m ^= low;
            }
          }
          if (k !== nl) throw new Error("recording: a broadcast's receiver mask does not hold its " + nl + " receivers");
        } else {
          let id = 0;
          for (let k = 0; k < nl; ++k) { id += r.varint(); receivers[k] = id; }
        }
        const p = r.u8();
        const palette = [];
        for (let k = 0; k < p; ++k) { palette.push(r.u8()); r.u8(); }
        const bits = bitsFor(p);
        const packed = r.bytes((nl * bits + 7) >> 3);
        if (bits === 0) verdicts.fill(palette[0]);
        else {
          const low = (1 << bits) - 1;
          for (let k = 0; k < nl; ++k) { const bit = k * bits; verdicts[k] = palette[(packed[bit >> 3] >> (bit & 7)) & low]; }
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
  const view = { rec: null, frame: 0, playing: false, speed: 1, cache: new Map(), drawn: { robots: 0, links: 0, broadcasts: 0 }, draws: 0, drawMs: 0,
                 decoding: 0 };

  // A frame's broadcasts as a few flat arrays (one message, no per-broadcast
  // objects to clone), and back.
  function flatten(list) {
    let links = 0, bytes = 0;
    for (const b of list) { links += b.receivers.length; bytes += b.bytes.length; }
    const n = list.length;
    const flat = { sender: new Uint32Array(n), sentNs: new Float64Array(n), travelling: new Uint32Array(n),
                   first: new Uint32Array(n + 1), byteAt: new Uint32Array(n + 1), receivers: new Uint32Array(links),
                   verdicts: new Uint8Array(links), bytes: new Uint8Array(bytes) };
    let k = 0, at = 0;
    list.forEach((b, i) => {
      flat.sender[i] = b.sender; flat.sentNs[i] = b.sentNs; flat.travelling[i] = b.travelling;
      flat.first[i] = k; flat.byteAt[i] = at;
      flat.receivers.set(b.receivers, k); flat.verdicts.set(b.verdicts, k); flat.bytes.set(b.bytes, at);
      k += b.receivers.length; at += b.bytes.length;
    });
    flat.first[n] = k; flat.byteAt[n] = at;
    return flat;
  }
  function unflatten(flat) {
    const out = [];
    for (let i = 0; i < flat.sender.length; ++i) {
      out.push({ sender: flat.sender[i], sentNs: flat.sentNs[i], travelling: flat.travelling[i],
                 bytes: flat.bytes.subarray(flat.byteAt[i], flat.byteAt[i + 1]),
                 receivers: flat.receivers.subarray(flat.first[i], flat.first[i + 1]),
                 verdicts: flat.verdicts.subarray(flat.first[i], flat.first[i + 1]) });
    }
    return out;
  }

  // Broadcasts are inflated and read in a worker made of the same functions,
  // off the thread that draws (a large swarm's frame takes longer to decode
  // than to draw). Without workers, or if one fails, they are read here.
  const decoder = (() => {
    try {
      if (typeof Worker === "undefined" || typeof Blob === "undefined") return null;
      const src = `"use strict";\n${Reader}\n${inflate}\n${bitsFor}\n${readBroadcasts}\n${flatten}\n` +
        "onmessage = async (e) => {\n" +
        "  const { id, payload, compressed, at, robots } = e.data;\n" +
        "  try {\n" +
        "    const bytes = compressed ? await inflate(payload) : payload;\n" +
        "    postMessage({ id, flat: flatten(readBroadcasts(new Reader(bytes, at), robots)) });\n" +
        "  } catch (err) { postMessage({ id, error: String((err && err.message) || err) }); }\n" +
        "};\n";
      const worker = new Worker(URL.createObjectURL(new Blob([src], { type: "text/javascript" })));
      const waiting = new Map();
      let next = 0, broken = false;
      worker.onmessage = (e) => {
        const w = waiting.get(e.data.id);
        waiting.delete(e.data.id);
        if (!w) return;
        if (e.data.error) w.reject(new Error(e.data.error)); else w.resolve(unflatten(e.data.flat));
      };
      worker.onerror = (e) => {
        e.preventDefault();
        broken = true;
        for (const w of waiting.values()) w.fallback();
        waiting.clear();
      };
      return (f, robots, local) => {
        if (broken) return local();
        return new Promise((resolve, reject) => {
          const id = next++;
          waiting.set(id, { resolve, reject, fallback: () => local().then(resolve, reject) });
          // A copy: the recording's own bytes stay here.
          const payload = (f.raw || f.compressed).slice();
          worker.postMessage({ id, payload, compressed: !f.raw, at: f.broadcastsAt, robots }, [payload.buffer]);
        });
      };
    } catch (e) {
      return null;
    }
  })();

  // Frame i's broadcasts, decoded once: the cache holds the promise, so a
  // prefetch and the draw that follows share one decoding.
  function broadcastsOf(i) {
    if (view.cache.has(i)) return view.cache.get(i);
    const f = view.rec.ticks[i];
    const robots = view.rec.header.robots.count;
    const local = async () => {
      const payload = f.raw || await inflate(f.compressed);
      return readBroadcasts(new Reader(payload, f.broadcastsAt), robots);
    };
    const list = decoder ? decoder(f, robots, local) : local();
    ++view.decoding;
    list.finally(() => --view.decoding).catch(() => {});
    list.catch(() => view.cache.delete(i));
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

  // ---- links --------------------------------------------------------------
  // A crowd of a thousand robots sends a hundred thousand links a frame: they
  // are rasterised here (one pixel wide, no antialiasing) into one bit per
  // verdict class and pixel, and each pixel is given the colour of the
  // classes that cover it, blended in class order at the class's alpha (as
  // stroking one path per class would: a class covers a pixel once however
  // many of its links cross it). Then one image is drawn over the arena.
  const links = { W: 0, H: 0, mask: null, img: null, px: null, layer: null, lut: new Map() };
  function linkLayer(W, H) {
    if (links.W !== W || links.H !== H) {
      links.W = W; links.H = H;
      links.mask = new Uint16Array(W * H);
      links.layer = document.createElement("canvas");
      links.layer.width = W; links.layer.height = H;
      links.img = links.layer.getContext("2d").createImageData(W, H);
      links.px = new Uint32Array(links.img.data.buffer);
    }
    return links;
  }
  const rgbOf = (hex) => [parseInt(hex.slice(1, 3), 16), parseInt(hex.slice(3, 5), 16), parseInt(hex.slice(5, 7), 16)];
  // Non-premultiplied RGBA (as ImageData holds it, little-endian) of the
  // classes in `bits` (bit k: classes[k]) blended in order over nothing.
  function blendOf(bits, classes) {
    let r = 0, gr = 0, b = 0, a = 0;
    for (let k = 0; k < classes.length; ++k) {
      if (!(bits & (1 << k))) continue;
      const c = classes[k], na = c.alpha + a * (1 - c.alpha);
      r = (c.rgb[0] * c.alpha + r * a * (1 - c.alpha)) / na;
      gr = (c.rgb[1] * c.alpha + gr * a * (1 - c.alpha)) / na;
      b = (c.rgb[2] * c.alpha + b * a * (1 - c.alpha)) / na;
      a = na;
    }
    return ((Math.round(a * 255) << 24) | (Math.round(b) << 16) | (Math.round(gr) << 8) | Math.round(r)) >>> 0;
  }
  function drawLinks(g, list, f, W, H, X, Y, scale) {
    const h = view.rec.header, L = linkLayer(W, H), mask = L.mask;
    mask.fill(0);
    // Verdict code -> class bit, classes in the order the codes first appear
    // (at most 16 a frame; further ones share the last bit).
    const bitOf = new Map(), classes = [];
    const counts = new Map();
    let ranges = $("show-range").checked ? new Path2D() : null;
    for (const bc of list) {
      const sx = X(f.x[bc.sender]), sy = Y(f.y[bc.sender]);
      if (ranges) { ranges.moveTo(sx + h.channel.range_m * scale, sy); ranges.arc(sx, sy, h.channel.range_m * scale, 0, 2 * Math.PI); }
      const rs = bc.receivers, vs = bc.verdicts;
      for (let k = 0; k < rs.length; ++k) {
        const code = vs[k];
        let bit = bitOf.get(code);
        if (bit === undefined) {
          const k2 = Math.min(classes.length, 15);
          if (classes.length < 16) {
            classes.push({ code, rgb: rgbOf(verdictColor(code)),
                           alpha: code === 2 ? 0.25 : code >= h.verdict_lost_base ? 0.35 : 0.8 });
          }
          bit = 1 << k2;
          bitOf.set(code, bit);
        }
        counts.set(code, (counts.get(code) || 0) + 1);
        // A DDA from the sender's pixel to the receiver's, in 16.16 fixed
        // point; positions are inside the arena, clamped to the last pixel.
        const ex = X(f.x[rs[k]]), ey = Y(f.y[rs[k]]);
        const dx = ex - sx, dy = ey - sy;
        const n = Math.ceil(Math.max(Math.abs(dx), Math.abs(dy)));
        const stepX = n > 0 ? ((dx / n) * 65536) | 0 : 0, stepY = n > 0 ? ((dy / n) * 65536) | 0 : 0;
        let x = (sx * 65536) | 0, y = (sy * 65536) | 0;
        for (let j = 0; j <= n; ++j, x += stepX, y += stepY) {
          const px = Math.min(Math.max(x >> 16, 0), W - 1), py = Math.min(Math.max(y >> 16, 0), H - 1);
          mask[py * W + px] |= bit;
        }
      }
      view.drawn.links += rs.length;
      ++view.drawn.broadcasts;
    }
    // Each combination of classes is blended once a frame.
    const px = L.px, lut = new Map();
    for (let i = 0; i < mask.length; ++i) {
      const m = mask[i];
      if (m === 0) { px[i] = 0; continue; }
      let c = lut.get(m);
      if (c === undefined) { c = blendOf(m, classes); lut.set(m, c); }
      px[i] = c;
    }
    L.layer.getContext("2d").putImageData(L.img, 0, 0);
    g.drawImage(L.layer, 0, 0);
    if (ranges) { g.strokeStyle = "rgba(31,119,180,0.25)"; g.lineWidth = 1; g.stroke(ranges); }
    for (const [code, n] of counts) {
      const name = code >= h.verdict_lost_base ? "lost:" + h.stages[code - h.verdict_lost_base] : h.verdicts[code];
      view.verdictCounts[name] = (view.verdictCounts[name] || 0) + n;
    }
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
      drawLinks(g, list, f, W, H, X, Y, scale);
    }
    // Robots: one path per state colour, the headings and the chosen robot's ring one each.
    const rad = Math.max(2, h.robots.radius_m * scale);
    const bodies = new Map(), heads = new Path2D(), carried = new Path2D();
    for (let i = 0; i < f.x.length; ++i) {
      const x = X(f.x[i]), y = Y(f.y[i]);
      const color = COLORS[STATE_GROUP[h.states[f.state[i]]]];
      let p = bodies.get(color);
      if (!p) { p = new Path2D(); bodies.set(color, p); }
      p.moveTo(x + rad, y); p.arc(x, y, rad, 0, 2 * Math.PI);
      heads.moveTo(x, y); heads.lineTo(x + rad * Math.cos(f.h[i]), y - rad * Math.sin(f.h[i]));
      if (f.carry[i]) carried.rect(x - rad / 2, y - rad / 2, rad, rad);
    }
    for (const [color, p] of bodies) { g.fillStyle = color; g.fill(p); }
    g.strokeStyle = "#222"; g.lineWidth = 1; g.stroke(heads);
    g.fillStyle = COLORS.block; g.fill(carried);
    if (h.belief_robot >= 0 && h.belief_robot < f.x.length) {
      const x = X(f.x[h.belief_robot]), y = Y(f.y[h.belief_robot]);
      g.strokeStyle = COLORS.ghost; g.lineWidth = 2; g.beginPath(); g.arc(x, y, rad + 3, 0, 2 * Math.PI); g.stroke();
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
    const t0 = performance.now();
    drawing = draw().catch((e) => status("error: " + e.message)).finally(() => {
      ++view.draws;
      view.drawMs += performance.now() - t0;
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
        else {
          seekFrame(view.frame + steps);
          // The frame likely drawn next is decoded while this one is drawn
          // (one at a time: frames skipped at speed are never decoded).
          const next = view.frame + steps;
          if ($("show-links").checked && view.decoding === 0 && next < view.rec.ticks.length) broadcastsOf(next).catch(() => {});
        }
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
    frameTick: (i) => view.rec.ticks[i].tick,
    // Plays from frame `from` at `speed` x simulated time (for the frame-rate benchmark).
    play: (from, speed) => { view.frame = from; view.speed = speed; if (!view.playing) $("play").click(); },
    pause: () => { if (view.playing) $("play").click(); },
    playing: () => view.playing,
    seekTick: async (t) => {
      const i = view.rec.ticks.findIndex((f) => f.tick >= t);
      await seekFrame(i < 0 ? view.rec.ticks.length - 1 : i);
      await drawing;
      return view.rec.ticks[view.frame].tick;
    },
    state: () => {
      const f = view.rec.ticks[view.frame];
      return { tick: f.tick, blocks: f.blocks, inaccuracies: f.inaccuracies, robotsDrawn: view.drawn.robots,
               broadcastsDrawn: view.drawn.broadcasts, linksDrawn: view.drawn.links, verdicts: view.verdictCounts,
               draws: view.draws, drawMs: view.drawMs };
    },
    belief: (cell) => {
      if (!view.beliefs) return null;
      const v = view.beliefs.get(cell);
      return v ? { state: v.state, block: v.block, tau: v.tau } : { state: 0, block: 0, tau: 0 };
    },
  };
})();
