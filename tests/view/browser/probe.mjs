// Opens an `emtm view` page in headless Chromium, runs a list of steps through the page's
// `window.emtmView` API and prints, as JSON, the console errors, the network requests and
// what the scene holds after each step. A step may `seekTime`, `follow` a body (or null) and
// take a `screenshot` of the whole page; every step reports the frame shown, its time, the
// springs and actuators the drawing drew, the world markers, the bodies' positions, the
// camera's target and how much of the scene's canvas is not background.
// Usage: node probe.mjs PAGE.html CHROMIUM STEPS.json
import { chromium } from "playwright-core";
import { pathToFileURL } from "node:url";
import { readFileSync } from "node:fs";
import path from "node:path";

const [page_path, executable, steps_path] = process.argv.slice(2);
const steps = JSON.parse(readFileSync(steps_path, "utf8"));
const browser = await chromium.launch({
  executablePath: executable,
  headless: true,
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
const result = { errors: [], requests: [], steps: [] };
try {
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  page.on("console", (message) => {
    if (message.type() === "error" || message.type() === "warning") result.errors.push(message.text());
  });
  page.on("pageerror", (error) => result.errors.push(String(error)));
  page.on("request", (request) => {
    if (!request.url().startsWith("file:")) result.requests.push(request.url());
  });
  await page.goto(pathToFileURL(path.resolve(page_path)).href);
  await page.waitForFunction(() => window.emtmView !== undefined, null, { timeout: 10000 });
  result.names = await page.evaluate(() => emtmView.names());
  result.frameCount = await page.evaluate(() => emtmView.frameCount());
  result.sourceRows = await page.evaluate(() => emtmView.sourceRows());
  result.times = await page.evaluate(() => {
    const times = [];
    for (let i = 0; i < emtmView.frameCount(); i++) { emtmView.seek(i); times.push(emtmView.time()); }
    emtmView.seek(0);
    return times;
  });
  for (const step of steps) {
    const state = await page.evaluate((step) => {
      if ("follow" in step) emtmView.follow(step.follow);
      if ("seekTime" in step) emtmView.seekTime(step.seekTime);
      const canvas = document.getElementById("scene");
      // Read from a copy: reading the page's own canvas would change how it is drawn.
      const copy = document.createElement("canvas");
      copy.width = canvas.width;
      copy.height = canvas.height;
      const context = copy.getContext("2d", { willReadFrequently: true });
      context.drawImage(canvas, 0, 0);
      const pixels = context.getImageData(0, 0, canvas.width, canvas.height).data;
      let drawn = 0;
      // Background is transparent; the ground grid is light grey. Count darker pixels.
      for (let i = 0; i < pixels.length; i += 4) {
        if (pixels[i + 3] > 0 && pixels[i] + pixels[i + 1] + pixels[i + 2] < 600) drawn++;
      }
      const positions = {};
      emtmView.names().forEach((name) => { positions[name] = emtmView.positionOf(name); });
      return {
        frame: emtmView.frame(),
        time: emtmView.time(),
        drawnElements: emtmView.drawnElements(),
        worldMarkers: emtmView.worldMarkers(),
        positions: positions,
        cameraTarget: emtmView.cameraTarget(),
        inkFraction: drawn / (pixels.length / 4),
        canvas: [canvas.width, canvas.height],
      };
    }, step);
    if (step.screenshot) await page.screenshot({ path: step.screenshot });
    result.steps.push(state);
  }
} finally {
  await browser.close();
}
console.log(JSON.stringify(result));
