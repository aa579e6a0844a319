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
  const errors = [];
  page.on("pageerror", (e) => errors.push(e.message));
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
  if (resultsDir && failures === 0) await makeResults(browser);
} finally {
  await browser.close();
  server.kill("SIGINT");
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

// results/view: set 9 and RCS under the default reading (text, which base.ini
// names; the README's `waggle run` example gives the same runs), the same
// seed and 2,000 ticks, robot 0's beliefs recorded; a screenshot of each at
// tick 1,990 (the last tick's broadcasts arrive after the run ends) and set
// 9's recording as one exported page.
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
    await p.close();
    if (name !== "set9") fs.rmSync(page);  // only set 9's page is kept
    console.log("made " + path.join(resultsDir, name + "_text_tick" + t + ".png"));
  }
}
const code = await new Promise((r) => server.on("exit", (c) => r(c)));
check(code === 0, `waggle view stops cleanly on SIGINT (exit ${code})`);
console.log(failures ? `${failures} check(s) failed` : "all checks passed");
process.exit(failures ? 1 : 0);
