// What both browser scripts share: Chromium launched headless and offline, an `emtm view`
// page opened with its console errors and network requests collected into `result`, and
// `window.emtmInkFraction()` in the page, how much of the scene's canvas is drawn.
import { chromium } from "playwright-core";
import { pathToFileURL } from "node:url";
import path from "node:path";

/** Launch Chromium at `executable`, open the page at `pagePath` and wait for its API. */
export async function openPage(pagePath, executable, result) {
  const browser = await chromium.launch({
    executablePath: executable,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
    page.on("console", (message) => {
      if (message.type() === "error" || message.type() === "warning") result.errors.push(message.text());
    });
    page.on("pageerror", (error) => result.errors.push(String(error)));
    page.on("request", (request) => {
      if (!request.url().startsWith("file:")) result.requests.push(request.url());
    });
    await page.addInitScript(() => {
      // The share of the scene's pixels darker than the light grey ground grid (the
      // background is transparent), read from a copy: reading the page's own canvas would
      // change how it is drawn.
      window.emtmInkFraction = () => {
        const canvas = document.getElementById("scene");
        const copy = document.createElement("canvas");
        copy.width = canvas.width;
        copy.height = canvas.height;
        const context = copy.getContext("2d", { willReadFrequently: true });
        context.drawImage(canvas, 0, 0);
        const pixels = context.getImageData(0, 0, canvas.width, canvas.height).data;
        let ink = 0;
        for (let i = 0; i < pixels.length; i += 4) {
          if (pixels[i + 3] > 0 && pixels[i] + pixels[i + 1] + pixels[i + 2] < 600) ink++;
        }
        return ink / (pixels.length / 4);
      };
    });
    await page.goto(pathToFileURL(path.resolve(pagePath)).href);
    await page.waitForFunction(() => window.emtmView !== undefined, null, { timeout: 10000 });
    return { browser, page };
  } catch (error) {
    await browser.close();
    throw error;
  }
}
