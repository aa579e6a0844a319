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
    lost: "#d62728", collided: "#ff7f0e", pending: "#1f77b4", external: "#17becf", selected: "#000000",
    belief_block: "rgba(228,0,124,0.5)", belief_empty: "rgba(31,119,180,0.3)", trail: "#e4007c",
  };
  // Robot state codes (header "states") to the four colours drawn.
  const STATE_GROUP = { explore: "explore", to_block: "to_block", pickup_wait: "waiting", drop_wait: "waiting",
                        to_nest: "carrying", in_nest: "carrying" };
  const LEGEND = [
    ["explore", "robot exploring (random walk)"], ["to_block", "robot going to a believed block"],
    ["waiting", "robot waiting (pick-up or drop penalty)"], ["carrying", "robot carrying a block to the nest"],
    ["external", "external node (emulator)"],
    ["nest", "nest", "square"], ["source", "block source", "square"],
    ["block", "block (a small square on a robot: carried)", "square"],
    ["belief_block", "chosen robot believes a block here (darker: fresher)", "square"],
    ["belief_empty", "chosen robot believes the cell empty (darker: fresher)", "square"],
    ["ghost", "ghost: a believed block where none is", "square"],
    ["integrated", "link: integrated into the receiver's beliefs", "line"],
    ["stale", "link: rejected as stale (older than what it knew)", "line"],
    ["discarded", "link: discarded by the receive draw, or rejected", "line"],
    ["lost", "link: lost by a channel stage", "line"], ["collided", "link: collided", "line"],
    ["pending", "link: in flight or not yet read", "line"],
    ["trail", "a claim's relays (provenance)", "line"],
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
      const receivers = new Uint32Array(nl), verdicts = new Uint8Array(nl), flags = new Uint8Array(nl);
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
        const palette = [], palFlags = [];
        for (let k = 0; k < p; ++k) { palette.push(r.u8()); palFlags.push(r.u8()); }
        const bits = bitsFor(p);
        const packed = r.bytes((nl * bits + 7) >> 3);
        if (bits === 0) { verdicts.fill(palette[0]); flags.fill(palFlags[0]); }
        else {
          const low = (1 << bits) - 1;
          for (let k = 0; k < nl; ++k) {
            const bit = k * bits, e = (packed[bit >> 3] >> (bit & 7)) & low;
            verdicts[k] = palette[e]; flags[k] = palFlags[e];
          }
        }
      }
      out.push({ sender, sentNs, bytes, travelling, receivers, verdicts, flags });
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
        this.rec = { header, ticks: [], beliefs: [], beliefsBy: new Map(), samples: [], nodes: [], end: null };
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
          if (!rec.beliefsBy.has(f.robot)) rec.beliefsBy.set(f.robot, []);
          rec.beliefsBy.get(f.robot).push(f);
        } else if (base === 3) {
          const f = { tick: r.i64(), values: [] };
          const n = r.u32();
          for (let i = 0; i < n; ++i) f.values.push(r.u64());
          rec.samples.push(f);
        } else if (base === 4) {
          rec.end = { blocks: r.u64(), inaccuracies: r.u64(), hash: r.u64(), ticks: r.i64() };
        } else if (base === 5) {
          // External nodes (waggle emulate) at a tick: id, x, y each.
          const f = { tick: r.i64() };
          const n = r.u32();
          f.id = new Uint32Array(n); f.x = new Float32Array(n); f.y = new Float32Array(n);
          for (let i = 0; i < n; ++i) { f.id[i] = r.u32(); f.x[i] = r.f32(); f.y[i] = r.f32(); }
          rec.nodes.push(f);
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
  const view = { rec: null, frame: 0, playing: false, speed: 1, cache: new Map(), drawn: { robots: 0, links: 0, broadcasts: 0, external: 0, trail: 0 },
                 draws: 0, drawMs: 0, decoding: 0, zoom: 1, panX: 0, panY: 0, selected: -1, trail: null, list: [], shown: null,
                 states: {}, verdictShown: {}, hover: null, overlays: [] };

  // A frame's broadcasts as a few flat arrays (one message, no per-broadcast
  // objects to clone), and back.
  function flatten(list) {
    let links = 0, bytes = 0;
    for (const b of list) { links += b.receivers.length; bytes += b.bytes.length; }
    const n = list.length;
    const flat = { sender: new Uint32Array(n), sentNs: new Float64Array(n), travelling: new Uint32Array(n),
                   first: new Uint32Array(n + 1), byteAt: new Uint32Array(n + 1), receivers: new Uint32Array(links),
                   verdicts: new Uint8Array(links), flags: new Uint8Array(links), bytes: new Uint8Array(bytes) };
    let k = 0, at = 0;
    list.forEach((b, i) => {
      flat.sender[i] = b.sender; flat.sentNs[i] = b.sentNs; flat.travelling[i] = b.travelling;
      flat.first[i] = k; flat.byteAt[i] = at;
      flat.receivers.set(b.receivers, k); flat.verdicts.set(b.verdicts, k); flat.flags.set(b.flags, k); flat.bytes.set(b.bytes, at);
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
                 verdicts: flat.verdicts.subarray(flat.first[i], flat.first[i + 1]),
                 flags: flat.flags.subarray(flat.first[i], flat.first[i + 1]) });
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

  // The robots whose beliefs the recording holds (header belief_robots, or
  // the older single belief_robot).
  function beliefRobots() {
    const h = view.rec.header;
    if (Array.isArray(h.belief_robots)) return h.belief_robots;
    return h.belief_robot >= 0 ? [h.belief_robot] : [];
  }
  // Whose beliefs are drawn: the selected robot's when recorded, else the first recorded.
  function beliefRobot() {
    const ids = beliefRobots();
    if (view.selected >= 0 && ids.includes(view.selected)) return view.selected;
    return ids.length ? ids[0] : -1;
  }
  // Robot `robot`'s beliefs at frame i: Map cell -> {state, block, tau}.
  function beliefsAt(i, robot) {
    const rec = view.rec;
    const frames = rec.beliefsBy ? rec.beliefsBy.get(robot) : null;
    if (!frames || !frames.length) return null;
    const tick = rec.ticks[i].tick;
    let k = -1;
    for (let j = 0; j < frames.length && frames[j].tick <= tick; ++j) if (frames[j].keyframe) k = j;
    if (k < 0) return null;
    const cells = new Map();
    const keep = 1 - rec.header.memory.rho;
    for (let j = k; j < frames.length && frames[j].tick <= tick; ++j) {
      const f = frames[j];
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
        // point; pixels outside the canvas (zoomed in) are skipped.
        const ex = X(f.x[rs[k]]), ey = Y(f.y[rs[k]]);
        const dx = ex - sx, dy = ey - sy;
        const n = Math.ceil(Math.max(Math.abs(dx), Math.abs(dy)));
        const stepX = n > 0 ? ((dx / n) * 65536) | 0 : 0, stepY = n > 0 ? ((dy / n) * 65536) | 0 : 0;
        let x = (sx * 65536) | 0, y = (sy * 65536) | 0;
        if (view.zoom === 1) {
          // Unzoomed every position is inside the arena: clamp the last pixel.
          for (let j = 0; j <= n; ++j, x += stepX, y += stepY) {
            const px = Math.min(Math.max(x >> 16, 0), W - 1), py = Math.min(Math.max(y >> 16, 0), H - 1);
            mask[py * W + px] |= bit;
          }
        } else {
          for (let j = 0; j <= n; ++j, x += stepX, y += stepY) {
            const px = x >> 16, py = y >> 16;
            if (px >= 0 && px < W && py >= 0 && py < H) mask[py * W + px] |= bit;
          }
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

  // ---- geometry: zoom and pan -------------------------------------------
  // World metres to canvas pixels: the arena fills the canvas's width at zoom
  // 1; (panX, panY) is the world point at the canvas's bottom-left corner.
  function geometry() {
    const a = view.rec.header.arena, cv = $("arena");
    const W = cv.width, base = W / a.width_m;
    const H = Math.round(a.height_m * base);
    const scale = base * view.zoom;
    return { W, H, base, scale, X: (x) => (x - view.panX) * scale, Y: (y) => H - (y - view.panY) * scale,
             toWorld: (px, py) => [px / scale + view.panX, (H - py) / scale + view.panY] };
  }
  function clampPan() {
    const a = view.rec.header.arena;
    const spanX = a.width_m / view.zoom, spanY = a.height_m / view.zoom;
    view.panX = Math.min(Math.max(view.panX, 0), a.width_m - spanX);
    view.panY = Math.min(Math.max(view.panY, 0), a.height_m - spanY);
  }
  // Zoom by `factor` keeping the world point under canvas pixel (px, py) still.
  function zoomAt(px, py, factor) {
    const g = geometry(), [wx, wy] = g.toWorld(px, py);
    view.zoom = Math.min(Math.max(view.zoom * factor, 1), 64);
    const scale = g.base * view.zoom;
    view.panX = wx - px / scale;
    view.panY = wy - (g.H - py) / scale;
    clampPan();
    return requestDraw();
  }

  // ---- packets ------------------------------------------------------------
  const STATE_NAMES = { 1: "unknown", 2: "empty", 3: "has_block" };
  // The paper's 6-byte packet (robots/message.h): x, y, state, reserved,
  // block id, pheromone byte.
  function decodePacket(bytes) {
    const hex = Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join(" ");
    if (bytes.length !== 6) return { hex, text: `${bytes.length} bytes (not a 6-byte belief packet)` };
    const p = { hex, x: bytes[0], y: bytes[1], state: STATE_NAMES[bytes[2]] || `invalid (${bytes[2]})`,
                reserved: bytes[3], block: bytes[4], pheromone: bytes[5] };
    p.text = `cell (${p.x}, ${p.y}), ${p.state}, block ${p.block}, pheromone byte ${p.pheromone} (≈ ${(p.pheromone / 255).toFixed(3)})`;
    return p;
  }
  function verdictName(code) {
    const h = view.rec.header;
    return code >= h.verdict_lost_base ? "lost:" + h.stages[code - h.verdict_lost_base] : h.verdicts[code];
  }
  // The filter group a verdict belongs to (the verdict checkboxes).
  function verdictGroup(code) {
    const h = view.rec.header;
    if (code >= h.verdict_lost_base) return "lost";
    const name = h.verdicts[code];
    return name === "integrated" || name === "stale" || name === "collided" || name === "pending" ? name : "rejected";
  }

  // ---- drawing ------------------------------------------------------------
  function robotVisible(f, i) {
    return view.states[STATE_GROUP[view.rec.header.states[f.state[i]]]] !== false;
  }
  // The broadcasts drawn: each with only the links the filters keep.
  function filtered(list, f) {
    const only = $("only-selected").checked && view.selected >= 0 ? view.selected : -1;
    const any = (o) => Object.values(o).some((v) => v === false);
    if (only < 0 && !any(view.verdictShown) && !any(view.states)) return list;  // nothing filtered: no copies
    const out = [];
    for (const bc of list) {
      if (!robotVisible(f, bc.sender)) continue;
      const keep = [];
      for (let k = 0; k < bc.receivers.length; ++k) {
        if (only >= 0 && bc.sender !== only && bc.receivers[k] !== only) continue;
        if (view.verdictShown[verdictGroup(bc.verdicts[k])] === false) continue;
        if (!robotVisible(f, bc.receivers[k])) continue;
        keep.push(k);
      }
      if (only >= 0 && bc.sender !== only && keep.length === 0) continue;
      if (keep.length === bc.receivers.length) { out.push(bc); continue; }
      out.push({ ...bc, receivers: Uint32Array.from(keep, (k) => bc.receivers[k]),
                 verdicts: Uint8Array.from(keep, (k) => bc.verdicts[k]), flags: Uint8Array.from(keep, (k) => bc.flags[k]) });
    }
    return out;
  }

  async function draw() {
    const rec = view.rec, h = rec.header, a = h.arena;
    const f = rec.ticks[view.frame];
    const cv = $("arena"), g = cv.getContext("2d");
    const geo = geometry(), { W, H, X, Y, scale } = geo;
    if (cv.height !== H) cv.height = H;
    g.clearRect(0, 0, W, H);
    g.fillStyle = COLORS.source;
    const s = a.source;
    if (a.distribution === "single_source" || a.distribution === "two_sources") g.fillRect(X(s.x0_m), Y(s.y1_m), (s.x1_m - s.x0_m) * scale, (s.y1_m - s.y0_m) * scale);
    g.fillStyle = COLORS.nest;
    const n = a.nest;
    g.fillRect(X(n.x_m - n.width_m / 2), Y(n.y_m + n.height_m / 2), n.width_m * scale, n.height_m * scale);
    const cell = a.cell_m * scale;
    const cellX = (c) => X((c % a.cols) * a.cell_m), cellY = (c) => Y((Math.floor(c / a.cols) + 1) * a.cell_m);
    if ($("show-grid").checked && cell >= 4) {
      g.strokeStyle = "#f0f0f0"; g.lineWidth = 1; g.beginPath();
      for (let cx = 0; cx <= a.cols; ++cx) { g.moveTo(X(cx * a.cell_m), 0); g.lineTo(X(cx * a.cell_m), H); }
      for (let cy = 0; cy <= a.rows; ++cy) { g.moveTo(0, Y(cy * a.cell_m)); g.lineTo(W, Y(cy * a.cell_m)); }
      g.stroke();
    }
    const truth = new Set();
    g.fillStyle = COLORS.block;
    for (const c of f.blockCells) {
      if (c < 0) continue;
      truth.add(c);
      g.fillRect(cellX(c) + 0.5, cellY(c) + 0.5, cell - 1, cell - 1);
    }
    // The chosen robot's beliefs: tau as shade, believed blocks where none is as ghosts.
    view.beliefs = null;
    view.beliefRobot = beliefRobot();
    if ($("show-beliefs").checked && view.beliefRobot >= 0) {
      const b = beliefsAt(view.frame, view.beliefRobot);
      view.beliefs = b;
      if (b) {
        for (const [c, v] of b) {
          const x = cellX(c), y = cellY(c);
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
    $("belief-robot").textContent = view.beliefRobot >= 0 ? view.beliefRobot : "(none recorded)";
    $("show-beliefs").disabled = beliefRobots().length === 0;
    // Broadcasts sent in the tick this frame ends.
    view.drawn.links = 0;
    view.drawn.broadcasts = 0;
    view.verdictCounts = {};
    view.shown = null;
    let list = null;
    if (f.broadcastCount > 0 && ($("show-links").checked || view.selected >= 0)) {
      list = await broadcastsOf(view.frame);
      if (rec.ticks[view.frame] !== f) return;  // seeked meanwhile
      view.list = list;
    } else {
      view.list = [];
    }
    if ($("show-links").checked && list) {
      view.shown = filtered(list, f);
      drawLinks(g, view.shown, f, W, H, X, Y, scale);
    }
    if (view.trail) drawTrail(g, geo);
    // Robots: one path per state colour, the headings and the chosen robot's ring one each.
    const rad = Math.max(2, h.robots.radius_m * scale);
    const bodies = new Map(), heads = new Path2D(), carried = new Path2D();
    view.drawn.robots = 0;
    for (let i = 0; i < f.x.length; ++i) {
      if (!robotVisible(f, i)) continue;
      ++view.drawn.robots;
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
    // External nodes (waggle emulate), when the recording has them.
    view.drawn.external = 0;
    const ext = externalAt(view.frame);
    if (ext) {
      g.fillStyle = COLORS.external; g.strokeStyle = "#0b5563"; g.lineWidth = 1.5;
      for (let k = 0; k < ext.id.length; ++k) {
        const x = X(ext.x[k]), y = Y(ext.y[k]);
        g.beginPath(); g.moveTo(x, y - rad - 2); g.lineTo(x + rad + 2, y); g.lineTo(x, y + rad + 2); g.lineTo(x - rad - 2, y); g.closePath();
        g.fill(); g.stroke();
        ++view.drawn.external;
      }
    }
    if (view.beliefRobot >= 0 && view.beliefRobot < f.x.length && view.beliefRobot !== view.selected) {
      const x = X(f.x[view.beliefRobot]), y = Y(f.y[view.beliefRobot]);
      g.strokeStyle = COLORS.ghost; g.lineWidth = 2; g.beginPath(); g.arc(x, y, rad + 3, 0, 2 * Math.PI); g.stroke();
    }
    if (view.selected >= 0 && view.selected < f.x.length) {
      const x = X(f.x[view.selected]), y = Y(f.y[view.selected]);
      g.strokeStyle = COLORS.selected; g.lineWidth = 2.5; g.beginPath(); g.arc(x, y, rad + 4, 0, 2 * Math.PI); g.stroke();
    }
    drawChart();
    readout(f);
    robotPanel(f);
    writeHash();
  }

  // The external nodes recorded at or before frame i's tick (frame type 5), or null.
  function externalAt(i) {
    const nodes = view.rec.nodes;
    if (!nodes || !nodes.length) return null;
    const tick = view.rec.ticks[i].tick;
    let best = null;
    for (const n of nodes) { if (n.tick > tick) break; best = n; }
    return best && best.tick === tick ? best : null;
  }

  // ---- a claim's provenance -------------------------------------------------
  // Every broadcast of the recording that carries the claim (cell x, y and
  // block): who sent it when, and who integrated it. Drawn as a tree: each
  // relay an edge from its sender to the robots that integrated it, at their
  // positions then, older ones fainter; the claimed cell outlined.
  async function traceClaim(x, y, block) {
    const rec = view.rec, robots = rec.header.robots.count;
    const events = [];
    for (let i = 0; i < rec.ticks.length; ++i) {
      const f = rec.ticks[i];
      if (f.broadcastCount === 0) continue;
      const payload = f.raw || await inflate(f.compressed);
      for (const bc of readBroadcasts(new Reader(payload, f.broadcastsAt), robots)) {
        const b = bc.bytes;
        if (b.length !== 6 || b[0] !== x || b[1] !== y || b[4] !== block) continue;
        const took = [];
        for (let k = 0; k < bc.receivers.length; ++k) if (rec.header.verdicts[bc.verdicts[k]] === "integrated") took.push(bc.receivers[k]);
        events.push({ frame: i, tick: f.tick, sender: bc.sender, sx: f.x[bc.sender], sy: f.y[bc.sender],
                      to: took.map((r) => [r, f.x[r], f.y[r]]) });
      }
    }
    const relays = new Set(events.map((e) => e.sender)), reached = new Set();
    for (const e of events) for (const [r] of e.to) reached.add(r);
    view.trail = { x, y, block, events, relays: relays.size, reached: reached.size,
                   first: events.length ? { tick: events[0].tick, robot: events[0].sender } : null };
    await requestDraw();
    return { broadcasts: events.length, relays: relays.size, reached: reached.size, first: view.trail.first,
             ticks: events.map((e) => e.tick) };
  }
  function drawTrail(g, geo) {
    const t = view.trail, a = view.rec.header.arena, { X, Y, scale } = geo;
    const tick = view.rec.ticks[view.frame].tick;
    const cell = a.cell_m * scale;
    g.strokeStyle = COLORS.trail; g.lineWidth = 3;
    g.strokeRect(X(t.x * a.cell_m) - 1, Y((t.y + 1) * a.cell_m) - 1, cell + 2, cell + 2);
    // Edges for the relays of the last 25 ticks (older ones as dots where
    // their senders stood), the first sender ringed.
    const shown = t.events.filter((e) => e.tick <= tick);
    const recent = tick - 25;
    if (shown.length) {
      const o = shown[0];
      g.strokeStyle = COLORS.trail; g.lineWidth = 2;
      g.beginPath(); g.arc(X(o.sx), Y(o.sy), 7, 0, 2 * Math.PI); g.stroke();
    }
    shown.forEach((e, k) => {
      const age = shown.length > 1 ? k / (shown.length - 1) : 1;
      if (e.tick <= recent) {
        g.fillStyle = `rgba(228,0,124,${0.05 + 0.25 * age})`;
        g.fillRect(X(e.sx) - 1, Y(e.sy) - 1, 2, 2);
        return;
      }
      g.strokeStyle = "rgba(228,0,124,0.55)"; g.lineWidth = 1;
      g.beginPath();
      for (const [, rx, ry] of e.to) { g.moveTo(X(e.sx), Y(e.sy)); g.lineTo(X(rx), Y(ry)); }
      g.stroke();
      g.fillStyle = `rgba(228,0,124,${0.3 + 0.7 * age})`;
      g.beginPath(); g.arc(X(e.sx), Y(e.sy), 3, 0, 2 * Math.PI); g.fill();
    });
    view.drawn.trail = shown.length;
  }

  // ---- the chart: any two series on one time axis, with axes ---------------
  // Per-frame series (B, I, P) and the samples' (series.csv's interval
  // counters and ratios made of them), each on its own axis.
  const SERIES = {
    B: { label: "blocks B (cumulative)", unit: "blocks", frame: (f) => f.blocks },
    I: { label: "inaccuracies I (cumulative)", unit: "cells", frame: (f) => f.inaccuracies },
    P: { label: "P = B / I", unit: "ratio", frame: (f) => (f.inaccuracies ? f.blocks / f.inaccuracies : 0) },
    delivery: { label: "delivery ratio (interval)", unit: "ratio", sample: (v) => v.int_delivered / Math.max(1, v.int_delivered + v.int_lost) },
    integrated: { label: "frames integrated (interval)", unit: "frames", sample: (v) => v.int_integrated },
    stale: { label: "frames rejected stale (interval)", unit: "frames", sample: (v) => v.int_rejected_stale },
    sent: { label: "frames sent (interval)", unit: "frames", sample: (v) => v.int_sent },
    seekers: { label: "crowding: robots seeking a block", unit: "robots", sample: (v) => v.seekers },
    targets: { label: "crowding: distinct targets", unit: "cells", sample: (v) => v.targets },
  };
  function seriesPoints(key, other) {
    const sp = SERIES[key], rec = other || view.rec;
    if (sp.frame) return rec.ticks.map((f) => [f.tick, sp.frame(f)]);
    const names = rec.header.series_fields;
    return rec.samples.map((smp) => {
      const v = {};
      names.forEach((n, i) => { v[n] = smp.values[i]; });
      return [smp.tick, sp.sample(v)];
    });
  }
  // Round axis ticks: about n steps of 1, 2 or 5 times a power of ten.
  function niceTicks(max, n) {
    if (!(max > 0)) return [0, 1];
    const raw = max / n, p = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw);
    const out = [];
    for (let v = 0; v <= max + step * 1e-9; v += step) out.push(Number(v.toPrecision(12)));
    if (out[out.length - 1] < max) out.push(Number((out[out.length - 1] + step).toPrecision(12)));
    return out;
  }
  const fmt = (v) => (Math.abs(v) >= 1e4 ? v.toExponential(1) : Number.isInteger(v) ? String(v) : v.toPrecision(3));
  const esc = (t) => String(t).replace(/&/g, "&amp;").replace(/</g, "&lt;");
  // The chart is rebuilt only when its series or the recording's length
  // change; each frame moves the current tick's line.
  let chartKey = "", chartX = null;
  function drawChart() {
    const rec = view.rec, el = $("chart");
    const W = 420, H = 220, L = 52, R = 52, T = 24, B = 38;
    const last = rec.ticks[rec.ticks.length - 1];
    const key = [$("series-a").value, $("series-b").value, rec.ticks.length, rec.samples.length, view.overlays.length].join("|");
    if (key === chartKey && chartX) {
      const x = chartX(rec.ticks[view.frame].tick);
      const now = el.querySelector(".now");
      now.setAttribute("x1", x); now.setAttribute("x2", x);
      return;
    }
    chartKey = key;
    const lastTick = Math.max(1, last.tick, ...view.overlays.map((o) => o.rec.ticks[o.rec.ticks.length - 1].tick));
    const xt = niceTicks(lastTick, 5), maxT = xt[xt.length - 1];
    const X = (t) => L + (W - L - R) * t / maxT;
    chartX = X;
    const parts = [`<rect x="${L}" y="${T}" width="${W - L - R}" height="${H - T - B}" fill="#fff" stroke="#ccc"/>`];
    const axis = (key, side, color) => {
      const pts = seriesPoints(key);
      // Other runs' recordings (overlaid) share the axis: dashed, in the same colour.
      const others = view.overlays.map((o) => seriesPoints(key, o.rec));
      const max = Math.max(1e-12, ...pts.map((p) => p[1]), ...others.flat().map((p) => p[1]));
      const yt = niceTicks(max, 4), top = yt[yt.length - 1];
      const Y = (v) => H - B - (H - T - B) * v / top;
      const ax = side === "left" ? L : W - R, dir = side === "left" ? -1 : 1;
      for (const v of yt) {
        parts.push(`<line x1="${ax}" x2="${ax + 4 * dir}" y1="${Y(v)}" y2="${Y(v)}" stroke="${color}"/>`);
        parts.push(`<text class="ytick ${side}" x="${ax + 6 * dir}" y="${Y(v) + 4}" fill="${color}" text-anchor="${side === "left" ? "end" : "start"}">${fmt(v)}</text>`);
      }
      parts.push(`<text class="ylabel ${side}" x="${side === "left" ? 4 : W - 4}" y="14" fill="${color}" text-anchor="${side === "left" ? "start" : "end"}">${esc(SERIES[key].label)} [${SERIES[key].unit}]</text>`);
      others.forEach((o, k) => {
        if (!o.length) return;
        const d = o.map((p, i) => (i ? "L" : "M") + X(p[0]).toFixed(1) + " " + Y(p[1]).toFixed(1)).join(" ");
        parts.push(`<path class="overlay ${side}" data-run="${k}" d="${d}" fill="none" stroke="${color}" stroke-opacity="0.55" ` +
                   `stroke-width="1" stroke-dasharray="${2 + 2 * (k % 3)} 2"/>`);
      });
      if (pts.length) {
        const d = pts.map((p, i) => (i ? "L" : "M") + X(p[0]).toFixed(1) + " " + Y(p[1]).toFixed(1)).join(" ");
        parts.push(`<path class="series ${side}" d="${d}" fill="none" stroke="${color}" stroke-width="1.5"/>`);
        if (pts.length < 30) for (const p of pts) parts.push(`<circle cx="${X(p[0])}" cy="${Y(p[1])}" r="2.5" fill="${color}"/>`);
      }
    };
    axis($("series-a").value, "left", "#2d3e50");
    axis($("series-b").value, "right", "#d62728");
    for (const t of xt) {
      parts.push(`<line x1="${X(t)}" x2="${X(t)}" y1="${H - B}" y2="${H - B + 4}" stroke="#444"/>`);
      parts.push(`<text class="xtick" x="${X(t)}" y="${H - B + 16}" text-anchor="middle" fill="#444">${fmt(t)}</text>`);
    }
    parts.push(`<text class="xlabel" x="${(L + W - R) / 2}" y="${H - 4}" text-anchor="middle" fill="#444">time [ticks of ${rec.header.tick_ms} ms]</text>`);
    const x = X(rec.ticks[view.frame].tick);
    parts.push(`<line class="now" x1="${x}" x2="${x}" y1="${T}" y2="${H - B}" stroke="#888" stroke-dasharray="3 2"/>`);
    el.innerHTML = parts.join("");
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

  // ---- the chosen robot ----------------------------------------------------
  function robotInfo(f, id) {
    const h = view.rec.header;
    const info = { id, state: h.states[f.state[id]], x: f.x[id], y: f.y[id], heading_deg: f.h[id] * 180 / Math.PI,
                   carrying: f.carry[id], sent: [], received: [] };
    for (const bc of view.list || []) {
      if (bc.sender === id) {
        const counts = {};
        for (const v of bc.verdicts) { const n = verdictName(v); counts[n] = (counts[n] || 0) + 1; }
        info.sent.push({ packet: decodePacket(bc.bytes), receivers: bc.receivers.length, travelling: bc.travelling, verdicts: counts });
      }
      for (let k = 0; k < bc.receivers.length; ++k) {
        if (bc.receivers[k] === id) info.received.push({ sender: bc.sender, packet: decodePacket(bc.bytes), verdict: verdictName(bc.verdicts[k]) });
      }
    }
    const b = beliefRobots().includes(id) ? beliefsAt(view.frame, id) : null;
    info.beliefs = b ? { recorded: true, known: b.size, blocks: [...b.values()].filter((v) => v.state === 2).length } : { recorded: false };
    return info;
  }
  function robotPanel(f) {
    const el = $("robot");
    if (view.selected < 0 || view.selected >= f.x.length) { el.innerHTML = "<p class=\"hint\">Click a robot (or type its id) to see its state, beliefs and packets; hover a link to read its frame.</p>"; return; }
    const r = robotInfo(f, view.selected);
    const rows = [
      `<h3>robot ${r.id}</h3>`,
      `<p>${esc(r.state)} at (${r.x.toFixed(2)}, ${r.y.toFixed(2)}) m, heading ${r.heading_deg.toFixed(0)}°${r.carrying ? ", carrying block " + r.carrying : ""}</p>`,
      r.beliefs.recorded ? `<p>beliefs: ${r.beliefs.known} cells known, ${r.beliefs.blocks} with a block (shown on the arena)</p>`
                         : `<p>beliefs: not recorded (record them with --record-beliefs ${r.id} or all)</p>`,
      `<p>sent this tick: ${r.sent.length ? "" : "nothing"}</p>`,
      ...r.sent.map((s) => `<p class="packet"><code>${s.packet.hex}</code> ${esc(s.packet.text)}; ${s.receivers} links, ${s.travelling} travelling; ${esc(JSON.stringify(s.verdicts))} <button class="trace" data-x="${s.packet.x}" data-y="${s.packet.y}" data-b="${s.packet.block}">trace claim</button></p>`),
      `<p>received this tick: ${r.received.length}</p>`,
      ...r.received.slice(0, 12).map((m) => `<p class="packet">from ${m.sender}: <code>${m.packet.hex}</code> ${esc(m.packet.text)} → ${esc(m.verdict)}</p>`),
    ];
    if (view.trail) {
      const t = view.trail;
      rows.push(`<p class="trail">claim cell (${t.x}, ${t.y}) block ${t.block}: ${t.events.length} broadcasts by ${t.relays} robots, integrated by ${t.reached}` +
                (t.first ? `; first sent at tick ${t.first.tick} by robot ${t.first.robot}` : "") + ` <button id="untrace">clear</button></p>`);
    }
    el.innerHTML = rows.join("");
    for (const btn of el.querySelectorAll("button.trace")) btn.onclick = () => traceClaim(Number(btn.dataset.x), Number(btn.dataset.y), Number(btn.dataset.b));
    const u = el.querySelector("#untrace");
    if (u) u.onclick = () => { view.trail = null; requestDraw(); };
  }
  // The robot under canvas pixel (px, py), or -1.
  function robotAt(px, py) {
    const f = view.rec.ticks[view.frame], geo = geometry();
    const rad = Math.max(6, view.rec.header.robots.radius_m * geo.scale + 2);
    let best = -1, bestD = rad * rad;
    for (let i = 0; i < f.x.length; ++i) {
      if (!robotVisible(f, i)) continue;
      const dx = geo.X(f.x[i]) - px, dy = geo.Y(f.y[i]) - py, d = dx * dx + dy * dy;
      if (d <= bestD) { bestD = d; best = i; }
    }
    return best;
  }
  // The drawn link nearest canvas pixel (px, py) within 4 px, or null.
  function linkAt(px, py) {
    if (!view.shown) return null;
    const f = view.rec.ticks[view.frame], geo = geometry();
    let best = null, bestD = 16;
    for (const bc of view.shown) {
      const sx = geo.X(f.x[bc.sender]), sy = geo.Y(f.y[bc.sender]);
      for (let k = 0; k < bc.receivers.length; ++k) {
        const r = bc.receivers[k], ex = geo.X(f.x[r]), ey = geo.Y(f.y[r]);
        const dx = ex - sx, dy = ey - sy, len2 = dx * dx + dy * dy;
        const u = len2 > 0 ? Math.min(1, Math.max(0, ((px - sx) * dx + (py - sy) * dy) / len2)) : 0;
        const qx = sx + u * dx - px, qy = sy + u * dy - py, d = qx * qx + qy * qy;
        if (d < bestD) {
          bestD = d;
          best = { sender: bc.sender, receiver: r, verdict: verdictName(bc.verdicts[k]), packet: decodePacket(bc.bytes), sentNs: bc.sentNs,
                   flags: linkFlags(bc.flags ? bc.flags[k] : 0) };
        }
      }
    }
    return best;
  }
  // A link's flags (recording.h): corrupted, duplicate, in flight when the run ended.
  function linkFlags(f) {
    const out = [];
    if (f & 1) out.push("corrupted");
    if (f & 2) out.push("a duplicate");
    if (f & 4) out.push("still in flight when the run ended");
    return out;
  }
  function tooltip(px, py, ev) {
    const tip = $("tip");
    const r = robotAt(px, py);
    let text = null;
    view.hover = null;
    if (r >= 0) {
      const f = view.rec.ticks[view.frame];
      text = `robot ${r}: ${view.rec.header.states[f.state[r]]}` + (f.carry[r] ? `, carrying block ${f.carry[r]}` : "") + " (click for details)";
      view.hover = { robot: r };
    } else {
      const l = linkAt(px, py);
      if (l) {
        view.hover = l;
        text = `sender ${l.sender} → receiver ${l.receiver}: ${l.verdict}` + (l.flags.length ? ` (${l.flags.join(", ")})` : "") +
               `\nframe ${l.packet.hex}\n${l.packet.text}\nsent at ${(l.sentNs / 1e9).toFixed(3)} s`;
      }
    }
    if (!text) { tip.hidden = true; return null; }
    tip.textContent = text;
    tip.hidden = false;
    const box = $("stage").getBoundingClientRect();
    tip.style.left = (ev.clientX - box.left + 14) + "px";
    tip.style.top = (ev.clientY - box.top + 14) + "px";
    return view.hover;
  }

  function legend() {
    $("legend").innerHTML = LEGEND.map(([k, text, shape]) =>
      `<span class="swatch ${shape || ""}" style="background:${COLORS[k]}" data-key="${k}"></span><span>${text}</span>`).join("");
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

  // Another run's recording (of the same scenario, another seed; or a sweep's
  // other point) overlaid on the chart.
  async function addOverlay(name, buf) {
    const rec = await parseRecording(buf);
    const h = rec.header;
    view.overlays.push({ name, rec });
    const list = $("overlays");
    list.innerHTML = view.overlays.map((o, k) =>
      `<span class="run" data-run="${k}">- - ${esc(o.name)} (seed ${o.rec.header.seed}, ${o.rec.ticks.length} frames)</span>`).join("");
    chartKey = "";
    drawChart();
    return { name, seed: h.seed, frames: rec.ticks.length };
  }

  // ---- export -------------------------------------------------------------
  function download(blob, name) {
    const url = URL.createObjectURL(blob);
    const link = document.createElement("a");
    link.href = url; link.download = name;
    document.body.appendChild(link); link.click(); link.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
  }
  function exportName(ext) {
    const h = view.rec.header;
    return `waggle_${h.controller}_seed${h.seed}_tick${view.rec.ticks[view.frame].tick}.${ext}`;
  }
  // The arena as drawn now, as a PNG (a data: URL).
  async function exportPng(save) {
    await drawing;
    const url = $("arena").toDataURL("image/png");
    if (save) download(await (await fetch(url)).blob(), exportName("png"));
    return url;
  }
  // A WebM video of the frames from tick `from` to tick `to`, each shown for
  // 1 / fps s, recorded from the canvas with the browser's MediaRecorder.
  async function exportVideo(from, to, fps, save) {
    if (typeof MediaRecorder === "undefined") throw new Error("this browser cannot record video (no MediaRecorder)");
    const wasPlaying = view.playing;
    if (wasPlaying) $("play").click();
    const first = Math.max(0, view.rec.ticks.findIndex((f) => f.tick >= from));
    let last = view.rec.ticks.findIndex((f) => f.tick >= to);
    if (last < 0) last = view.rec.ticks.length - 1;
    const stream = $("arena").captureStream(0);
    const track = stream.getVideoTracks()[0];
    const type = ["video/webm;codecs=vp9", "video/webm;codecs=vp8", "video/webm"].find((t) => MediaRecorder.isTypeSupported(t));
    const recorder = new MediaRecorder(stream, type ? { mimeType: type } : undefined);
    const chunks = [];
    recorder.ondataavailable = (e) => { if (e.data && e.data.size) chunks.push(e.data); };
    const stopped = new Promise((r) => { recorder.onstop = r; });
    recorder.start();
    const wait = (ms) => new Promise((r) => setTimeout(r, ms));
    for (let i = first; i <= last; ++i) {
      await seekFrame(i);
      await drawing;
      if (track.requestFrame) track.requestFrame();
      await wait(1000 / fps);
    }
    recorder.stop();
    await stopped;
    const blob = new Blob(chunks, { type: recorder.mimeType || "video/webm" });
    if (save) download(blob, exportName("webm"));
    return blob;
  }

  // ---- the page's state in its address (#tick=...&robot=...&claim=x,y,b&zoom=k,x,y)
  let hashWritten = "", hashAt = 0;
  function writeHash() {
    // At most twice a second while playing (the address bar is slow to update).
    const now = performance.now();
    if (view.playing && now - hashAt < 500) return;
    hashAt = now;
    const parts = ["tick=" + view.rec.ticks[view.frame].tick];
    if (view.selected >= 0) parts.push("robot=" + view.selected);
    if (view.trail) parts.push(`claim=${view.trail.x},${view.trail.y},${view.trail.block}`);
    if (view.zoom !== 1) parts.push(`zoom=${view.zoom.toFixed(3)},${view.panX.toFixed(2)},${view.panY.toFixed(2)}`);
    const text = "#" + parts.join("&");
    if (text !== hashWritten && !view.live) { hashWritten = text; history.replaceState(null, "", text); }
  }
  async function readHash() {
    const q = new URLSearchParams(location.hash.slice(1));
    if (q.has("zoom")) {
      const [k, x, y] = q.get("zoom").split(",").map(Number);
      if (k >= 1) { view.zoom = Math.min(k, 64); view.panX = x || 0; view.panY = y || 0; clampPan(); }
    }
    if (q.has("robot")) view.selected = Number(q.get("robot"));
    if (q.has("claim")) {
      const [x, y, b] = q.get("claim").split(",").map(Number);
      await traceClaim(x, y, b);
    }
    if (q.has("tick")) {
      const t = Number(q.get("tick"));
      const i = view.rec.ticks.findIndex((f) => f.tick >= t);
      await seekFrame(i < 0 ? view.rec.ticks.length - 1 : i);
    }
  }

  function setSpeedMenu(speed) {
    const sel = $("speed");
    const value = String(speed);
    if (![...sel.options].some((o) => o.value === value)) {
      const o = document.createElement("option");
      o.value = value; o.textContent = value + "×";
      const after = [...sel.options].find((x) => Number(x.value) > speed);
      sel.insertBefore(o, after || null);
    }
    sel.value = value;
  }

  function wire() {
    $("play").onclick = () => { view.playing = !view.playing; carry = 0; $("play").textContent = view.playing ? "pause" : "play"; };
    $("step").onclick = () => seekFrame(view.frame + 1);
    $("back").onclick = () => seekFrame(view.frame - 1);
    $("speed").onchange = (e) => { view.speed = Number(e.target.value); };
    $("seek").oninput = (e) => seekFrame(Number(e.target.value));
    for (const id of ["show-links", "show-range", "show-beliefs", "show-grid", "only-selected"]) $(id).onchange = () => requestDraw();
    for (const el of document.querySelectorAll("#filters input[data-verdict]")) {
      el.onchange = () => { view.verdictShown[el.dataset.verdict] = el.checked; requestDraw(); };
    }
    for (const el of document.querySelectorAll("#filters input[data-state]")) {
      el.onchange = () => { view.states[el.dataset.state] = el.checked; requestDraw(); };
    }
    $("series-a").onchange = $("series-b").onchange = () => { chartKey = ""; drawChart(); };
    $("overlay").onchange = async (e) => {
      for (const file of e.target.files) {
        try {
          await addOverlay(file.name, await file.arrayBuffer());
        } catch (err) {
          status("error: " + file.name + ": " + err.message);
        }
      }
      e.target.value = "";
    };
    $("robot-id").onchange = (e) => {
      const id = Number(e.target.value);
      view.selected = Number.isInteger(id) && id >= 0 && id < view.rec.header.robots.count ? id : -1;
      requestDraw();
    };
    const cv = $("arena");
    const pixel = (e) => {
      const r = cv.getBoundingClientRect();
      return [(e.clientX - r.left) * cv.width / r.width, (e.clientY - r.top) * cv.height / r.height];
    };
    let drag = null;
    cv.addEventListener("mousedown", (e) => { drag = { at: pixel(e), panX: view.panX, panY: view.panY, moved: false }; });
    window.addEventListener("mouseup", (e) => {
      if (drag && !drag.moved && e.target === cv) {
        const [px, py] = pixel(e);
        const r = robotAt(px, py);
        const l = r < 0 ? linkAt(px, py) : null;
        view.selected = r >= 0 ? r : l ? l.sender : -1;
        $("robot-id").value = view.selected >= 0 ? view.selected : "";
        requestDraw();
      }
      drag = null;
    });
    cv.addEventListener("mousemove", (e) => {
      const [px, py] = pixel(e);
      if (drag) {
        const dx = px - drag.at[0], dy = py - drag.at[1];
        if (Math.abs(dx) + Math.abs(dy) > 3) drag.moved = true;
        if (drag.moved && view.zoom > 1) {
          const scale = geometry().scale;
          view.panX = drag.panX - dx / scale; view.panY = drag.panY + dy / scale;
          clampPan();
          requestDraw();
        }
        return;
      }
      tooltip(px, py, e);
    });
    cv.addEventListener("mouseleave", () => { $("tip").hidden = true; });
    cv.addEventListener("wheel", (e) => {
      e.preventDefault();
      const [px, py] = pixel(e);
      zoomAt(px, py, e.deltaY < 0 ? 1.25 : 0.8);
    }, { passive: false });
    cv.addEventListener("dblclick", () => { view.zoom = 1; view.panX = 0; view.panY = 0; requestDraw(); });
    $("zoom-in").onclick = () => zoomAt(cv.width / 2, cv.height / 2, 1.5);
    $("zoom-out").onclick = () => zoomAt(cv.width / 2, cv.height / 2, 1 / 1.5);
    $("zoom-reset").onclick = () => { view.zoom = 1; view.panX = 0; view.panY = 0; requestDraw(); };
    $("export-png").onclick = () => exportPng(true).catch((e) => status("error: " + e.message));
    $("export-video").onclick = () => {
      const t = view.rec.ticks[view.frame].tick, span = Number($("video-ticks").value) || 500;
      status("recording video…");
      exportVideo(t, t + span, 10, true).then((b) => status("video: " + Math.round(b.size / 1024) + " KiB"), (e) => status("error: " + e.message));
    };
    document.addEventListener("keydown", (e) => {
      if (e.target && e.target.tagName === "INPUT" && e.target.type === "number") return;
      if (e.key === " ") { e.preventDefault(); $("play").click(); }
      if (e.key === "ArrowRight") seekFrame(view.frame + 1);
      if (e.key === "ArrowLeft") seekFrame(view.frame - 1);
      if (e.key === "+" || e.key === "=") zoomAt(cv.width / 2, cv.height / 2, 1.5);
      if (e.key === "-") zoomAt(cv.width / 2, cv.height / 2, 1 / 1.5);
    });
    legend();
    requestAnimationFrame(loop);
  }

  function titles() {
    const h = view.rec.header;
    $("title").textContent = `${h.controller}, ${h.robots.count} robots, ${h.ticks} ticks of ${h.tick_ms} ms, channel ${h.channel.spec}, seed ${h.seed}`;
    $("belief-robot").textContent = beliefRobots().length ? beliefRobots()[0] : "(none recorded)";
    $("show-beliefs").disabled = beliefRobots().length === 0;
    if (!beliefRobots().length) $("show-beliefs").checked = false;
    $("robot-id").max = h.robots.count - 1;
    $("seek").max = view.rec.ticks.length - 1;
  }

  async function start(buf) {
    view.rec = await parseRecording(buf);
    titles();
    const h = view.rec.header;
    status(view.rec.ticks.length + " frames, every " + h.record_every + " ticks" + (view.rec.end ? "" : " (no end frame)"));
    await seekFrame(0);
    await readHash();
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
          if (m.live) { resolve({ live: ws, speed: m.speed }); return; }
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
    if (got && got.live) {
      if (got.speed > 0) setSpeedMenu(got.speed);
      await startLive(got.live);
    }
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
               externalDrawn: view.drawn.external, beliefRobot: view.beliefRobot, zoom: view.zoom,
               filters: { states: { ...view.states }, verdicts: { ...view.verdictShown } },
               draws: view.draws, drawMs: view.drawMs };
    },
    // Canvas pixel and page (client) position of robot i in the frame shown.
    robotScreen: (i) => {
      const f = view.rec.ticks[view.frame], geo = geometry(), cv = $("arena"), r = cv.getBoundingClientRect();
      const px = geo.X(f.x[i]), py = geo.Y(f.y[i]);
      return { px, py, clientX: r.left + px * r.width / cv.width, clientY: r.top + py * r.height / cv.height };
    },
    // Page position of a point a fraction u along the link from robot a to robot b.
    linkScreen: (a, b, u) => {
      const f = view.rec.ticks[view.frame], geo = geometry(), cv = $("arena"), r = cv.getBoundingClientRect();
      const px = geo.X(f.x[a]) + u * (geo.X(f.x[b]) - geo.X(f.x[a])), py = geo.Y(f.y[a]) + u * (geo.Y(f.y[b]) - geo.Y(f.y[a]));
      return { clientX: r.left + px * r.width / cv.width, clientY: r.top + py * r.height / cv.height };
    },
    // The frame's broadcasts as decoded: sender, bytes (hex), receivers and verdict names.
    broadcasts: async () => (await broadcastsOf(view.frame)).map((b) => ({
      sender: b.sender, hex: decodePacket(b.bytes).hex, receivers: Array.from(b.receivers),
      verdicts: Array.from(b.verdicts, verdictName) })),
    selected: () => view.selected,
    select: async (i) => { view.selected = i; await requestDraw(); return robotInfo(view.rec.ticks[view.frame], i); },
    robotInfo: (i) => robotInfo(view.rec.ticks[view.frame], i),
    hover: () => view.hover,
    zoom: () => ({ zoom: view.zoom, panX: view.panX, panY: view.panY }),
    traceClaim,
    trail: () => view.trail && { cell: [view.trail.x, view.trail.y], block: view.trail.block, broadcasts: view.trail.events.length,
                                 relays: view.trail.relays, reached: view.trail.reached, first: view.trail.first, drawn: view.drawn.trail },
    exportPng: () => exportPng(false),
    exportVideo: async (from, to, fps) => {
      const b = await exportVideo(from, to, fps || 10, false);
      return { type: b.type, size: b.size, head: Array.from(new Uint8Array(await b.slice(0, 4).arrayBuffer())) };
    },
    drawn: () => ({ ...view.drawn }),
    // Overlays another recording's series on the chart (bytes as an array or ArrayBuffer).
    addOverlay: (name, bytes) => addOverlay(name, bytes instanceof ArrayBuffer ? bytes : new Uint8Array(bytes).buffer),
    overlays: () => view.overlays.map((o) => ({ name: o.name, seed: o.rec.header.seed, frames: o.rec.ticks.length })),
    belief: (cell) => {
      if (!view.beliefs) return null;
      const v = view.beliefs.get(cell);
      return v ? { state: v.state, block: v.block, tau: v.tau } : { state: 0, block: 0, tau: 0 };
    },
  };
})();
