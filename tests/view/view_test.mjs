// The viewer in a real browser: records a short set 9 run, serves it with
// `waggle view`, loads the page in the system Chromium (headless, through
// puppeteer-core; no browser is downloaded) and checks what it shows against
// the run's series.csv and against `waggle view --frame` (waggle's own
// reader). Screenshots go to OUT_DIR.
//
//   node tests/view/view_test.mjs WAGGLE SCENARIOS_DIR OUT_DIR [RESULTS_DIR]
//
// Exit status 0 when every check holds; each failure is printed. With
// RESULTS_DIR it then makes the README's pictures there (see makeResults).
import { spawn, execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { launchChromium, urlOf } from "./browser.mjs";


const [waggle, scenarios, outDir, resultsDir] = process.argv.slice(2);
if (!waggle || !scenarios || !outDir) {
  console.error("usage: node view_test.mjs WAGGLE SCENARIOS_DIR OUT_DIR");
  process.exit(2);
}
fs.rmSync(outDir, { recursive: true, force: true });
fs.mkdirSync(outDir, { recursive: true });

let failures = 0;
const check = (ok, what) => {
  console.log((ok ? "ok   " : "FAIL ") + what);
  if (!ok) ++failures;
};

// A short set 9 run, recorded every 5 ticks with robot 0's beliefs.
const ticks = 3000;
execFileSync(waggle, ["run", path.join(scenarios, "set9.ini"), "--runs", "1", "--ticks", String(ticks), "--seed", "7",
  "--record", "rec.wgr", "--record-beliefs", "0", "--out", path.join(outDir, "run"), "-q"], { stdio: ["ignore", "ignore", "inherit"] });
const runDir = path.join(outDir, "run", "set9", "run_000");
const rec = path.join(runDir, "rec.wgr");
const series = fs.readFileSync(path.join(runDir, "series.csv"), "utf8").trim().split("\n");
const cols = series[0].split(",");
const rows = series.slice(1).map((l) => Object.fromEntries(l.split(",").map((v, i) => [cols[i], Number(v)])));
const frame = (t) => JSON.parse(execFileSync(waggle, ["view", rec, "--frame", String(t)], { encoding: "utf8" }));

// waggle view on a free port of 127.0.0.1; the URL is its first line.
const server = spawn(waggle, ["view", rec], { stdio: ["ignore", "pipe", "inherit"] });
const url = await urlOf(server);
check(url.startsWith("http://127.0.0.1:"), "waggle view listens on loopback: " + url);

const browser = await launchChromium();
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1400, height: 900 });
  const errors = [], missing = [];
  page.on("pageerror", (e) => errors.push(e.message));
  page.on("response", (r) => { if (r.status() === 404) missing.push(r.url()); });
  await page.goto(url, { waitUntil: "load" });
  await page.evaluate(() => window.waggleViewer.ready);
  const header = await page.evaluate(() => window.waggleViewer.header());

  // The robot count drawn is the scenario's.
  let st = await page.evaluate(() => window.waggleViewer.state());
  check(st.robotsDrawn === 128 && header.robots.count === 128, `128 robots drawn (drew ${st.robotsDrawn})`);

  // B and I at sample ticks equal series.csv's.
  for (const t of [1000, 2000, 3000]) {
    const shown = await page.evaluate((t) => window.waggleViewer.seekTick(t), t);
    st = await page.evaluate(() => window.waggleViewer.state());
    const row = rows.find((r) => r.tick === t);
    check(shown === t && row && st.blocks === row.cum_blocks && st.inaccuracies === row.cum_inaccuracies,
      `tick ${t}: B ${st.blocks} and I ${st.inaccuracies} equal series.csv's (${row && row.cum_blocks}, ${row && row.cum_inaccuracies})`);
  }

  // Broadcasts drawn where the recording has them, verdict by verdict.
  let t = 1500;
  let want = frame(t);
  await page.evaluate((t) => window.waggleViewer.seekTick(t), t);
  st = await page.evaluate(() => window.waggleViewer.state());
  check(want.broadcasts > 0 && st.broadcastsDrawn === want.broadcasts && st.linksDrawn === want.links,
    `tick ${want.tick}: ${st.broadcastsDrawn} broadcasts, ${st.linksDrawn} links drawn; the recording holds ${want.broadcasts}, ${want.links}`);
  check(JSON.stringify(Object.entries(st.verdicts || {}).sort()) === JSON.stringify(Object.entries(want.verdicts).sort()),
    `tick ${want.tick}: verdicts drawn ${JSON.stringify(st.verdicts)} equal the recording's ${JSON.stringify(want.verdicts)}`);

  // The chosen robot's belief overlay matches the recorded beliefs.
  for (t of [500, 2555]) {
    want = frame(t);
    await page.evaluate((t) => window.waggleViewer.seekTick(t), t);
    const cells = want.beliefs.filter((_, i) => i % Math.max(1, Math.floor(want.beliefs.length / 6)) === 0).slice(0, 8);
    let same = cells.length > 0;
    for (const [cell, state, block, tau] of cells) {
      const b = await page.evaluate((c) => window.waggleViewer.belief(c), cell);
      same = same && b && b.state === state && b.block === block && Math.abs(b.tau - tau) < 1e-6;
    }
    check(same, `tick ${want.tick}: robot 0's belief in ${cells.length} cells (of ${want.beliefs.length} known) as recorded`);
  }
  await page.evaluate((t) => window.waggleViewer.seekTick(t), 2500);
  await page.screenshot({ path: path.join(outDir, "set9_tick2500.png") });

  await checkInstrument(page, frame);
  check(missing.length === 0, "no request answered 404" + (missing.length ? ": " + missing.join(", ") : ""));

  // Play advances.
  await page.evaluate((t) => window.waggleViewer.seekTick(t), 0);
  await page.select("#speed", "64");
  await page.click("#play");
  await new Promise((r) => setTimeout(r, 1500));
  st = await page.evaluate(() => window.waggleViewer.state());
  check(st.tick > 0, `playing advances the ticks (tick ${st.tick} after 1.5 s at 64x)`);
  check(errors.length === 0, "no script errors" + (errors.length ? ": " + errors.join("; ") : ""));

  // The exported page shows the same thing offline.
  const exported = path.join(outDir, "set9.html");
  execFileSync(waggle, ["view", rec, "--export", exported], { stdio: "ignore" });
  const offline = await browser.newPage();
  await offline.goto("file://" + path.resolve(exported), { waitUntil: "load" });
  await offline.evaluate(() => window.waggleViewer.ready);
  await offline.evaluate((t) => window.waggleViewer.seekTick(t), 2000);
  const ost = await offline.evaluate(() => window.waggleViewer.state());
  const row = rows.find((r) => r.tick === 2000);
  check(ost.blocks === row.cum_blocks && ost.robotsDrawn === 128, "the exported page reads the same recording offline");
  await checkLive(browser);
  await checkEmulated(browser);
  if (resultsDir && failures === 0) await makeResults(browser);
} finally {
  await browser.close();
  server.kill("SIGINT");
}

// The viewer as an instrument: the legend, picking a robot, reading a link's
// frame, zoom, filters, the chart's axes, a claim's provenance, PNG and video.
async function checkInstrument(page, frame) {
  const V = (fn, ...args) => page.evaluate(fn, ...args);
  // The legend names every mark and is in view at 1400 x 900.
  const legend = await V(() => {
    const el = document.getElementById("legend");
    return { text: el.textContent, bottom: el.getBoundingClientRect().bottom };
  });
  const marks = ["nest", "block source", "believes a block", "believes the cell empty", "ghost", "external node", "in flight", "provenance"];
  check(marks.every((m) => legend.text.includes(m)) && legend.bottom <= 900,
    `the legend names ${marks.join(", ")} and ends above the fold (bottom at ${Math.round(legend.bottom)} px of 900)`);

  const t = 1500;
  await V((t) => window.waggleViewer.seekTick(t), t);
  const want = frame(t);
  const list = await V(() => window.waggleViewer.broadcasts());
  const hexOf = new Map(list.map((b) => [b.sender, b.hex]));

  // Click a robot far from the others: it is picked, and its panel shows its
  // state and the frame it sent, decoded.
  const lonely = await V(() => {
    const n = window.waggleViewer.header().robots.count;
    let best = -1, bestD = -1;
    for (let i = 0; i < n; ++i) {
      const a = window.waggleViewer.robotScreen(i);
      let d = 1e9;
      for (let j = 0; j < n; ++j) if (j !== i) { const b = window.waggleViewer.robotScreen(j); d = Math.min(d, Math.hypot(a.px - b.px, a.py - b.py)); }
      if (d > bestD) { bestD = d; best = i; }
    }
    return best;
  });
  const at = await V((i) => window.waggleViewer.robotScreen(i), lonely);
  await page.mouse.click(at.clientX, at.clientY);
  await V(() => new Promise((r) => setTimeout(r, 100)));
  const picked = await V(() => window.waggleViewer.selected());
  const panel = await V(() => document.getElementById("robot").textContent);
  const info = await V((i) => window.waggleViewer.robotInfo(i), lonely);
  const sentOk = hexOf.has(lonely) ? panel.includes(hexOf.get(lonely)) && info.sent.length === 1 : info.sent.length === 0;
  check(picked === lonely && panel.includes("robot " + lonely) && panel.includes(info.state) && sentOk,
    `clicking robot ${lonely} picks it; its panel shows its state (${info.state}) and ${hexOf.has(lonely) ? "its frame " + hexOf.get(lonely) : "that it sent nothing"}`);
  // Robot 0's beliefs are recorded: its panel says how many cells it knows, as the recording has.
  const r0 = await V(() => window.waggleViewer.select(0));
  check(r0.beliefs.recorded && r0.beliefs.known === want.beliefs.length,
    `robot 0's panel: ${r0.beliefs.known} cells known, the recording's ${want.beliefs.length}`);
  const received = list.reduce((n, b) => n + b.receivers.filter((r) => r === 0).length, 0);
  check(r0.received.length === received, `robot 0's panel lists the ${received} frames it received this tick`);
  await V(() => window.waggleViewer.select(-1));

  // Hover the middle of a link: the tooltip shows its sender, receiver,
  // verdict and frame, as the decoded broadcasts have them.
  const b = list.find((x) => x.receivers.length > 0);
  const mid = await V((a, r) => window.waggleViewer.linkScreen(a, r, 0.5), b.sender, b.receivers[0]);
  await page.mouse.move(mid.clientX, mid.clientY);
  await V(() => new Promise((r) => setTimeout(r, 100)));
  const hov = await V(() => window.waggleViewer.hover());
  const tip = await V(() => document.getElementById("tip").textContent);
  const bc = hov && list.find((x) => x.sender === hov.sender);
  const k = bc ? bc.receivers.indexOf(hov.receiver) : -1;
  check(hov && bc && k >= 0 && bc.verdicts[k] === hov.verdict && hov.packet.hex === bc.hex &&
        tip.includes(`sender ${hov.sender}`) && tip.includes(`receiver ${hov.receiver}`) && tip.includes(bc.hex),
    `hovering a link shows its frame: ${hov ? `${hov.sender} -> ${hov.receiver}, ${hov.verdict}, ${hov.packet.hex}` : "nothing"}`);
  await page.mouse.move(5, 5);

  // Filters: without the stale links, the links drawn are the others.
  await page.click('#filters input[data-verdict="stale"]');
  await V(() => new Promise((r) => setTimeout(r, 200)));
  let st = await V(() => window.waggleViewer.state());
  const stale = want.verdicts.stale || 0;
  check(stale > 0 && st.linksDrawn === want.links - stale && !("stale" in st.verdicts),
    `the stale filter hides the ${stale} stale links (${st.linksDrawn} of ${want.links} drawn)`);
  await page.click('#filters input[data-verdict="stale"]');
  // Robots of the most common state group hidden: the others are drawn.
  const groupOf = { explore: "explore", to_block: "to_block", pickup_wait: "waiting", drop_wait: "waiting", to_nest: "carrying", in_nest: "carrying" };
  const counts = {};
  for (let i = 0; i < 128; ++i) {
    const g = groupOf[(await V((i) => window.waggleViewer.robotInfo(i), i)).state];
    counts[g] = (counts[g] || 0) + 1;
  }
  const group = Object.keys(counts).sort((a, b) => counts[b] - counts[a])[0];
  await page.click(`#filters input[data-state="${group}"]`);
  await V(() => new Promise((r) => setTimeout(r, 200)));
  st = await V(() => window.waggleViewer.state());
  check(st.robotsDrawn === 128 - counts[group], `the ${group} filter hides those ${counts[group]} robots (${st.robotsDrawn} drawn)`);
  await page.click(`#filters input[data-state="${group}"]`);

  // Zoom at a robot: the point under the cursor stays put, the arena grows.
  const z0 = await V((i) => window.waggleViewer.robotScreen(i), lonely);
  await page.mouse.move(z0.clientX, z0.clientY);
  for (let i = 0; i < 4; ++i) await page.mouse.wheel({ deltaY: -100 });
  await V(() => new Promise((r) => setTimeout(r, 300)));
  const z = await V(() => window.waggleViewer.zoom());
  const z1 = await V((i) => window.waggleViewer.robotScreen(i), lonely);
  check(z.zoom > 2 && Math.hypot(z1.clientX - z0.clientX, z1.clientY - z0.clientY) < 2,
    `the wheel zooms in at the cursor (zoom ${z.zoom.toFixed(2)}, robot ${lonely} moved ${Math.hypot(z1.clientX - z0.clientX, z1.clientY - z0.clientY).toFixed(2)} px)`);
  await page.screenshot({ path: path.join(outDir, "zoomed.png") });
  await page.click("#zoom-reset");

  // The chart's axes: labels with units on both sides and along time.
  const axes = await V(() => ({
    x: document.querySelector("#chart .xlabel").textContent, left: document.querySelector("#chart .ylabel.left").textContent,
    right: document.querySelector("#chart .ylabel.right").textContent, xticks: document.querySelectorAll("#chart .xtick").length,
    yticks: document.querySelectorAll("#chart .ytick.left").length }));
  check(axes.x.startsWith("time [ticks") && axes.left.includes("blocks B") && axes.left.includes("[blocks]") &&
        axes.right.includes("inaccuracies I") && axes.xticks >= 3 && axes.yticks >= 3,
    `the chart has axes: "${axes.x}", "${axes.left}", "${axes.right}", ${axes.xticks} time ticks`);
  await page.select("#series-a", "delivery");
  const left = await V(() => document.querySelector("#chart .ylabel.left").textContent);
  check(left.includes("delivery ratio"), `the left axis plots another series: "${left}"`);
  await page.select("#series-a", "B");
  // Another run's recording overlaid: its series share the axes, dashed.
  const other = path.join(outDir, "other");
  execFileSync(waggle, ["run", path.join(scenarios, "set9.ini"), "--runs", "1", "--ticks", "1000", "--seed", "8",
    "--record", "rec.wgr", "--out", other, "-q"], { stdio: ["ignore", "ignore", "inherit"] });
  const input = await page.$("#overlay");
  await input.uploadFile(path.join(other, "set9", "run_000", "rec.wgr"));
  await V(() => new Promise((r) => setTimeout(r, 500)));
  const over = await V(() => ({ runs: window.waggleViewer.overlays(), paths: document.querySelectorAll("#chart path.overlay").length,
                                 listed: document.getElementById("overlays").textContent }));
  check(over.runs.length === 1 && over.runs[0].frames === 201 && over.paths === 2 && over.listed.includes("rec.wgr"),
    `another run's recording is overlaid on both axes (${over.runs.length} run, ${over.paths} dashed series: ${over.listed})`);

  // A claim's provenance: who broadcast a claimed block, and who took it.
  const claim = list.map((x) => x.hex.split(" ").map((h) => parseInt(h, 16))).find((p) => p[2] === 3);
  const trace = await V((x, y, blk) => window.waggleViewer.traceClaim(x, y, blk), claim[0], claim[1], claim[4]);
  const trail = await V(() => window.waggleViewer.trail());
  check(trace.broadcasts > 0 && trace.first.tick <= t && trace.relays > 0 && trail.drawn > 0,
    `the claim at cell (${claim[0]}, ${claim[1]}) block ${claim[4]}: ${trace.broadcasts} broadcasts by ${trace.relays} robots, ` +
    `integrated by ${trace.reached}, first at tick ${trace.first && trace.first.tick}`);
  await page.screenshot({ path: path.join(outDir, "provenance.png") });

  // Export: a PNG of the arena, and a short WebM video.
  const png = await V(() => window.waggleViewer.exportPng());
  const bytes = Buffer.from(png.split(",")[1], "base64");
  check(bytes.subarray(1, 4).toString() === "PNG" && bytes.readUInt32BE(16) === 960,
    `PNG export: ${bytes.length} bytes, ${bytes.readUInt32BE(16)} x ${bytes.readUInt32BE(20)} px`);
  const video = await V(() => window.waggleViewer.exportVideo(1500, 1600, 20));
  check(video.size > 1000 && video.head.join(",") === "26,69,223,163",
    `video export: ${video.type}, ${video.size} bytes, WebM (EBML) header`);
}

// waggle view --live: the page follows a running simulation, pause holds
// it, step lets one frame through, and closing the page leaves the run (and
// the server) going.
async function checkLive(browser) {
  const live = spawn(waggle, ["view", "--live", path.join(scenarios, "set9.ini"), "--ticks", "5000", "--speed", "25"],
    { stdio: ["ignore", "pipe", "inherit"] });
  try {
    const liveUrl = await urlOf(live);
    const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
    const page = await browser.newPage();
    await page.goto(liveUrl, { waitUntil: "load" });
    await page.evaluate(() => window.waggleViewer.ready);
    const t0 = await page.evaluate(() => window.waggleViewer.newestTick());
    await sleep(2000);
    const t1 = await page.evaluate(() => window.waggleViewer.newestTick());
    const isLive = await page.evaluate(() => window.waggleViewer.live());
    const speed = await page.evaluate(() => document.getElementById("speed").value);
    check(speed === "25", `live: the speed menu shows the run's speed (${speed}x)`);
    // 25x real time at 200 ms a tick is 125 ticks a second.
    check(isLive && t1 > t0 + 50, `live: the page follows the run (tick ${t0} then ${t1} two seconds later)`);
    const shown = await page.evaluate(() => window.waggleViewer.state().tick);
    check(Math.abs(shown - t1) <= 10, `live: the view follows the newest frame (shows ${shown}, newest ${t1})`);
    await page.click("#play");  // pause
    await sleep(600);
    const p0 = await page.evaluate(() => window.waggleViewer.newestTick());
    await sleep(1500);
    const p1 = await page.evaluate(() => window.waggleViewer.newestTick());
    check(p1 - p0 <= 10, `live: pause holds the run (tick ${p0}, then ${p1} 1.5 s later)`);
    await page.click("#step");
    await sleep(1000);
    const p2 = await page.evaluate(() => window.waggleViewer.newestTick());
    check(p2 > p1 && p2 - p1 <= 20, `live: step lets one frame through (tick ${p1} to ${p2})`);
    await page.click("#play");  // resume
    await page.close();  // the run goes on without a page
    await sleep(1000);
    const again = await browser.newPage();
    await again.goto(liveUrl, { waitUntil: "load" });
    await again.evaluate(() => window.waggleViewer.ready);
    await sleep(1500);
    const t2 = await again.evaluate(() => window.waggleViewer.newestTick());
    check(t2 > p2, `live: after the page closed the run went on, and a new page joins it (tick ${t2})`);
    await again.screenshot({ path: path.join(outDir, "live.png") });
    await again.close();
  } finally {
    live.kill("SIGINT");
  }
  const code = await new Promise((r) => (live.exitCode !== null ? r(live.exitCode) : live.on("exit", (c) => r(c))));
  check(code === 0, `live: waggle view --live stops cleanly on SIGINT (exit ${code})`);
}

// waggle emulate --view: an external node (a Python client of the bridge,
// net/bridge/clients/waggle_radio.py) is drawn where it stands, marked as such.
async function checkEmulated(browser) {
  const source = path.resolve(scenarios, "..");
  const emu = spawn(waggle, ["emulate", path.join(scenarios, "set9.ini"), "--speed", "5", "--ticks", "300", "--view"],
    { stdio: ["ignore", "pipe", "inherit"] });
  let node = null;
  try {
    let out = "";
    const addr = await new Promise((resolve, reject) => {
      emu.stdout.on("data", (d) => {
        out += d;
        const u = out.match(/on udp 127\.0\.0\.1:(\d+)/), v = out.match(/shown at (http:\/\/127\.0\.0\.1:\d+\/)/);
        if (u && v) resolve({ udp: Number(u[1]), url: v[1] });
      });
      emu.on("exit", (c) => reject(new Error("waggle emulate exited with " + c)));
      setTimeout(() => reject(new Error("waggle emulate printed no addresses in 20 s")), 20000);
    });
    const client = "import sys, time\nsys.path.insert(0, sys.argv[1])\nimport waggle_radio as wr\n" +
      "n = wr.Node(('127.0.0.1', int(sys.argv[2])), x=12.0, y=6.0)\nt = time.monotonic() + 8\n" +
      "while time.monotonic() < t:\n    n.send(wr.encode_packet(60, 30, wr.HAS_BLOCK, 200, 1.0)); n.receive(0.05)\nn.close()\n";
    node = spawn("python3", ["-c", client, path.join(source, "net", "bridge", "clients"), String(addr.udp)], { stdio: "ignore" });
    const page = await browser.newPage();
    await page.goto(addr.url, { waitUntil: "load" });
    await page.evaluate(() => window.waggleViewer.ready);
    await new Promise((r) => setTimeout(r, 3000));
    const st = await page.evaluate(() => window.waggleViewer.state());
    const legend = await page.evaluate(() => document.getElementById("legend").textContent);
    check(st.externalDrawn === 1 && legend.includes("external node"),
      `emulate --view: the external node is drawn, marked as such (${st.externalDrawn} drawn at tick ${st.tick})`);
    await page.close();
  } finally {
    if (node) node.kill();
    emu.kill("SIGINT");
  }
  await new Promise((r) => (emu.exitCode !== null ? r() : emu.on("exit", () => r())));
}

// results/view: set 9 and RCS under the default reading (text, which base.ini
// names; the README's `waggle run` example gives the same runs), the same
// seed and 2,000 ticks, robot 0's beliefs recorded; a screenshot of each at
// tick 1,990 and set 9's recording as one exported page. Then set 9's jam as
// an instrument shows it: robot 0 picked (its panel), and the claim most
// broadcast at that tick traced (its provenance), saved as a picture and as
// the page's address (results/view/set9_jam.txt).
async function makeResults(browser) {
  fs.mkdirSync(resultsDir, { recursive: true });
  const ticks = 2000, t = 1990;
  for (const name of ["set9", "rcs"]) {
    const out = path.join(outDir, "results_" + name);
    execFileSync(waggle, ["run", path.join(scenarios, name + ".ini"), "--runs", "1", "--ticks", String(ticks),
      "--seed", "1", "--record", "rec.wgr", "--record-beliefs", "0", "--out", out, "-q"], { stdio: ["ignore", "ignore", "inherit"] });
    const file = path.join(out, name, "run_000", "rec.wgr");
    const page = path.join(resultsDir, name + "_text_2000.html");
    execFileSync(waggle, ["view", file, "--export", page], { stdio: "ignore" });
    const p = await browser.newPage();
    await p.setViewport({ width: 1400, height: 820 });
    await p.goto("file://" + path.resolve(page), { waitUntil: "load" });
    await p.evaluate(() => window.waggleViewer.ready);
    await p.evaluate((t) => window.waggleViewer.seekTick(t), t);
    await p.screenshot({ path: path.join(resultsDir, name + "_text_tick" + t + ".png") });
    console.log("made " + path.join(resultsDir, name + "_text_tick" + t + ".png"));
    if (name === "set9") await makeJam(p, page, t);
    await p.close();
    if (name !== "set9") fs.rmSync(page);  // only set 9's page is kept
  }
}

async function makeJam(p, page, t) {
  await p.setViewport({ width: 1400, height: 900 });
  const list = await p.evaluate(() => window.waggleViewer.broadcasts());
  const claims = new Map();
  for (const b of list) {
    const bytes = b.hex.split(" ").map((h) => parseInt(h, 16));
    if (bytes[2] !== 3) continue;
    const key = `${bytes[0]},${bytes[1]},${bytes[4]}`;
    claims.set(key, (claims.get(key) || 0) + 1);
  }
  const [claim] = [...claims.entries()].sort((a, b) => b[1] - a[1])[0];
  const [x, y, blk] = claim.split(",").map(Number);
  const trace = await p.evaluate((x, y, b) => window.waggleViewer.traceClaim(x, y, b), x, y, blk);
  const robot0 = await p.evaluate(() => window.waggleViewer.select(0));
  await p.screenshot({ path: path.join(resultsDir, "set9_jam_provenance.png") });
  const same = robot0.received.filter((m) => m.packet.x === x && m.packet.y === y && m.packet.block === blk).length;
  fs.writeFileSync(path.join(resultsDir, "set9_jam.csv"),
    "tick,cell_x,cell_y,block,broadcasts,relays,reached,first_tick,first_robot,robot0_received,robot0_received_this_claim\n" +
    [t, x, y, blk, trace.broadcasts, trace.relays, trace.reached, trace.first.tick, trace.first.robot,
     robot0.received.length, same].join(",") + "\n");
  const hash = await p.evaluate(() => location.hash);
  fs.writeFileSync(path.join(resultsDir, "set9_jam.txt"),
    `set9_text_2000.html${hash}\n` +
    `The claim most broadcast at tick ${t}: cell (${x}, ${y}), block ${blk}; ${trace.broadcasts} broadcasts by ` +
    `${trace.relays} robots in the recording's frames, integrated by ${trace.reached} robots, first sent at tick ` +
    `${trace.first.tick} by robot ${trace.first.robot}.\n`);
  console.log("made " + path.join(resultsDir, "set9_jam_provenance.png"));
}
const code = await new Promise((r) => server.on("exit", (c) => r(c)));
check(code === 0, `waggle view stops cleanly on SIGINT (exit ${code})`);
console.log(failures ? `${failures} check(s) failed` : "all checks passed");
process.exit(failures ? 1 : 0);
