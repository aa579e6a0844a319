// The viewer's frame-rate benchmark (not a test: it prints figures and a
// verdict against the 30 frames/s target, and fails only if it cannot run).
// Records set 9 with 1,000 robots at the paper's density
// (scenarios/scale/set9_1000.ini), serves it with `waggle view`, loads the
// page in the system Chromium (headless) at a laptop's 1280 x 800 and
// measures, over the last FRAMES recorded frames (the crowd at its densest,
// every layer on: robots, blocks, broadcasts coloured by verdict, robot 0's
// beliefs, B and I):
//   - draw time: each frame drawn alone (seek, await the drawing), median
//     and 95th percentile in ms;
//   - frames/s while playing: the page's own play loop at a speed that
//     advances at least one recorded frame per animation frame, over those
//     frames again and again for SECONDS s (bounded above by the browser's
//     animation rate, 60/s).
// Headless Chromium here draws the canvas in software (--disable-gpu), so the
// figures bound what a laptop's GPU-backed canvas does from below.
//
//   node tests/view/fps.mjs WAGGLE SCENARIOS_DIR OUT_DIR [TICKS] [FRAMES] [SECONDS]
//
// Writes OUT_DIR/fps.csv (the figures, one row); the recording is made in a scratch
// folder and removed.
import { spawn, execFileSync } from "node:child_process";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { launchChromium, urlOf } from "./browser.mjs";


const [waggle, scenarios, outDir, ticksArg, framesArg, secondsArg] = process.argv.slice(2);
if (!waggle || !scenarios || !outDir) {
  console.error("usage: node fps.mjs WAGGLE SCENARIOS_DIR OUT_DIR [TICKS] [FRAMES] [SECONDS]");
  process.exit(2);
}
const ticks = Number(ticksArg || 3000), frames = Number(framesArg || 100), seconds = Number(secondsArg || 5);
fs.mkdirSync(outDir, { recursive: true });

// The recording (about 33 MB at 3,000 ticks) goes to a scratch folder.
const scratch = fs.mkdtempSync(path.join(os.tmpdir(), "waggle-fps-"));
const scenario = path.join(scenarios, "scale", "set9_1000.ini");
execFileSync(waggle, ["run", scenario, "--runs", "1", "--ticks", String(ticks), "--seed", "1", "--record", "fps.wgr",
  "--record-beliefs", "0", "--out", scratch, "--force", "-q"], { stdio: ["ignore", "ignore", "inherit"] });
const rec = path.join(scratch, "set9_1000", "run_000", "fps.wgr");

const server = spawn(waggle, ["view", rec], { stdio: ["ignore", "pipe", "ignore"] });
const browser = await launchChromium();
let status = 0;
try {
  const url = await urlOf(server);
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 800 });
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
  await page.goto(url, { waitUntil: "load" });
  await page.evaluate(() => window.waggleViewer.ready);
  const n = await page.evaluate(() => window.waggleViewer.frames());
  const header = await page.evaluate(() => window.waggleViewer.header());
  const first = Math.max(0, n - frames);

  // Each frame alone: warm once (frames are inflated on first use), then time.
  const timeFrames = (links) => page.evaluate(async (first, n, links) => {
    const v = window.waggleViewer, out = [];
    const box = document.getElementById("show-links");
    if (box.checked !== links) box.click();
    let drawn = 0;
    for (let pass = 0; pass < 2; ++pass) {
      for (let i = first; i < n; ++i) {
        const t0 = performance.now();
        await v.seekTick(v.frameTick(i));
        if (pass === 1) { out.push(performance.now() - t0); drawn += v.state().linksDrawn; }
      }
    }
    return { ms: out.sort((a, b) => a - b), links: drawn / out.length, robots: v.state().robotsDrawn };
  }, first, n, links);
  const q = (sorted, p) => sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))];
  const bare = await timeFrames(false);
  const single = await timeFrames(true);

  // Playing: the page's loop, at least one recorded frame per 1/60 s, over
  // the last FRAMES frames again and again until SECONDS pass.
  const speed = Math.ceil((header.tick_ms * header.record_every) / (1000 / 60));
  const played = await page.evaluate(async (first, speed, seconds) => {
    const v = window.waggleViewer;
    const d0 = v.state().draws, t0 = performance.now();
    while (performance.now() - t0 < seconds * 1000) {
      if (!v.playing()) v.play(first, speed);
      await new Promise((r) => setTimeout(r, 20));
    }
    const s = (performance.now() - t0) / 1000;
    v.pause();
    return { draws: v.state().draws - d0, seconds: s };
  }, first, speed, seconds);
  const playFps = played.draws / played.seconds;

  const result = {
    robots: single.robots, frames_timed: single.ms.length, links_per_frame: Math.round(single.links),
    draw_ms_median: Number(q(single.ms, 0.5).toFixed(2)), draw_ms_p95: Number(q(single.ms, 0.95).toFixed(2)),
    fps_from_median_draw: Number((1000 / q(single.ms, 0.5)).toFixed(1)),
    fps_playing: Number(playFps.toFixed(1)), played_s: Number(played.seconds.toFixed(2)),
    without_links_draw_ms_median: Number(q(bare.ms, 0.5).toFixed(2)),
    without_links_fps_from_median_draw: Number((1000 / q(bare.ms, 0.5)).toFixed(1)),
    target_fps: 30, viewport: "1280x800", renderer: "headless Chromium software canvas (--disable-gpu)",
    cpus: os.cpus().length, ticks, seed: 1, scenario: "scenarios/scale/set9_1000.ini",
  };
  if (errors.length) { console.error("page errors: " + errors.join("; ")); status = 1; }
  if (single.robots !== 1000) { console.error(`drew ${single.robots} robots, expected 1000`); status = 1; }
  // One CSV row (what `waggle prose` quotes from).
  const cols = Object.keys(result);
  const cell = (v) => (typeof v === "string" && /[",]/.test(v) ? `"${v.replace(/"/g, '""')}"` : String(v));
  fs.writeFileSync(path.join(outDir, "fps.csv"), cols.join(",") + "\n" + cols.map((c) => cell(result[c])).join(",") + "\n");
  console.log(`${result.robots} robots, ${result.links_per_frame} links a frame: draw ${result.draw_ms_median} ms median ` +
    `(${result.draw_ms_p95} ms p95), ${result.fps_from_median_draw} frames/s from the median draw, ` +
    `${result.fps_playing} frames/s playing; without broadcasts ${result.without_links_draw_ms_median} ms, ` +
    `${result.without_links_fps_from_median_draw} frames/s; target 30 frames/s: ` +
    `${result.fps_playing >= 30 ? "met" : "NOT met"} playing with every layer`);
} catch (e) {
  console.error(e.stack || String(e));
  status = 1;
} finally {
  await browser.close();
  server.kill();
  fs.rmSync(scratch, { recursive: true, force: true });
}
process.exit(status);
