// Opens an `emtm view` page in headless Chromium, runs a list of steps through the page's
// `window.emtmView` API and prints, as JSON, the console errors, the network requests and
// what the scene holds after each step. A step may `seekTime`, `follow` a body (or null) and
// take a `screenshot` of the whole page; every step reports the frame shown, its time, the
// springs and actuators the drawing drew, the world markers, the bodies' positions, the
// camera's target and how much of the scene's canvas is not background.
// Usage: node probe.mjs PAGE.html CHROMIUM STEPS.json
import { readFileSync } from "node:fs";
import { openPage } from "./page.mjs";

const [page_path, executable, steps_path] = process.argv.slice(2);
const steps = JSON.parse(readFileSync(steps_path, "utf8"));
const result = { errors: [], requests: [], steps: [] };
const { browser, page } = await openPage(page_path, executable, result);
try {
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
      const inkFraction = window.emtmInkFraction();
      const positions = {};
      emtmView.names().forEach((name) => { positions[name] = emtmView.positionOf(name); });
      return {
        frame: emtmView.frame(),
        time: emtmView.time(),
        drawnElements: emtmView.drawnElements(),
        worldMarkers: emtmView.worldMarkers(),
        positions: positions,
        cameraTarget: emtmView.cameraTarget(),
        inkFraction: inkFraction,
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
