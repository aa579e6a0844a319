// What the viewer's browser scripts share: the URL a `waggle view` process
// prints when it listens, and the system Chromium, headless, through
// puppeteer-core (no browser is downloaded; CHROMIUM names another).
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const puppeteer = require("puppeteer-core");

export const urlOf = (proc) => new Promise((resolve, reject) => {
  let out = "";
  proc.stdout.on("data", (d) => {
    out += d;
    const m = out.match(/at (http:\/\/127\.0\.0\.1:\d+\/)/);
    if (m) resolve(m[1]);
  });
  proc.on("exit", (code) => reject(new Error("waggle view exited with " + code)));
  setTimeout(() => reject(new Error("waggle view printed no URL in 20 s")), 20000);
});

export const launchChromium = () => puppeteer.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
});
