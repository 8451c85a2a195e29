// Drives an `emtm view` page in headless Chromium and prints what it finds as JSON:
// console errors, network requests, the scene's objects, positions after moving the time
// slider to its end with the keyboard, screenshots at the first and last frame, and one of
// the whole page (`page.png`, README's picture) with how much of the scene is drawn.
// Usage: node check.mjs PAGE.html OUT_DIR [CHROMIUM]
import path from "node:path";
import { openPage } from "./page.mjs";

const [page_path, out_dir, executable = "/usr/bin/chromium"] = process.argv.slice(2);
const result = { errors: [], requests: [] };
const { browser, page } = await openPage(page_path, executable, result);
try {
  const scene = page.locator("#scene");
  const state = () => page.evaluate(() => ({
    frame: emtmView.frame(),
    time: emtmView.time(),
    cargo: emtmView.positionOf("cargo"),
    jib: emtmView.positionOf("jib"),
    tip: emtmView.pointOf("jib", "tip"),
    slider: Number(document.getElementById("slider").value),
  }));
  result.bodyCount = await page.evaluate(() => emtmView.bodyCount());
  result.pointMassCount = await page.evaluate(() => emtmView.pointMassCount());
  result.names = await page.evaluate(() => emtmView.names());
  result.frameCount = await page.evaluate(() => emtmView.frameCount());
  result.marks = await page.locator("#marks span").count();
  result.start = await state();
  await scene.screenshot({ path: path.join(out_dir, "start.png") });
  await page.focus("#slider");
  await page.keyboard.press("End");
  result.end = await state();
  await scene.screenshot({ path: path.join(out_dir, "end.png") });
  // Orbit: a drag across the scene turns the camera.
  const box = await scene.boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 40, { steps: 5 });
  await page.mouse.up();
  await scene.screenshot({ path: path.join(out_dir, "orbit.png") });
  // Play from the start for a moment.
  await page.evaluate(() => emtmView.seek(0));
  await page.click("#play");
  await page.waitForTimeout(400);
  result.playing = await state();
  await page.click("#play");
  // The page as README shows it: the run at 40 % of its time, the camera as it opens.
  await page.reload();
  await page.waitForFunction(() => window.emtmView !== undefined, null, { timeout: 10000 });
  result.readme = await page.evaluate(() => {
    const last = emtmView.frameCount() - 1;
    emtmView.seek(0);
    const t0 = emtmView.time();
    emtmView.seek(last);
    emtmView.seekTime(t0 + 0.4 * (emtmView.time() - t0));
    return { time: emtmView.time(), inkFraction: window.emtmInkFraction() };
  });
  await page.screenshot({ path: path.join(out_dir, "page.png") });
} finally {
  await browser.close();
}
console.log(JSON.stringify(result));
