// End-to-end check of the viewer in headless Chromium (Debian `chromium`, driven by
// playwright-core): open the page, ask for grasps, wait for the page state, screenshot the
// canvas, step to the next grasp. Started by crates/serve/tests/browser.rs.
//
//   node e2e/viewer.mjs URL OUT.png N OBJECT_ID INSTRUCTION
//
// Prints one line `ODG_STATE {json}` with the page state after generating and after stepping.
import { chromium } from "playwright-core";

const [url, out, n, objectId, instruction] = process.argv.slice(2);
if (!url || !out || !n || !objectId || !instruction) {
  console.error("usage: node e2e/viewer.mjs URL OUT.png N OBJECT_ID INSTRUCTION");
  process.exit(2);
}
const executablePath = process.env.CHROMIUM || "/usr/bin/chromium";
const browser = await chromium.launch({
  executablePath,
  headless: true,
  // --no-sandbox: the tests run as root in CI. SwiftShader: WebGL without a GPU.
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
});
try {
  const page = await browser.newPage({ viewport: { width: 900, height: 600 } });
  page.on("console", (m) => console.log(`[page ${m.type()}] ${m.text()}`));
  page.on("pageerror", (e) => console.log(`[page error] ${e.message}`));
  await page.goto(url);
  await page.waitForFunction(() => window.__odg && (window.__odg.ready || window.__odg.error), null, { timeout: 60000 });
  const start = await page.evaluate(() => ({ ...window.__odg }));
  if (!start.ready) throw new Error(`the page did not get ready: ${start.error}`);
  await page.selectOption("#object", objectId);
  await page.fill("#instruction", instruction);
  await page.fill("#n", String(n));
  await page.click("#generate");
  await page.waitForFunction(() => window.__odg.drawn || window.__odg.error, null, { timeout: 120000 });
  const generated = await page.evaluate(() => ({ ...window.__odg }));
  await page.locator("#view canvas").screenshot({ path: out });
  await page.click("#next");
  await page.waitForFunction(() => window.__odg.current === 1 || window.__odg.error, null, { timeout: 10000 });
  const stepped = await page.evaluate(() => ({ ...window.__odg }));
  const metricsRows = await page.locator("#metrics tr").count();
  console.log(`ODG_STATE ${JSON.stringify({ start, generated, stepped, metricsRows })}`);
} finally {
  await browser.close();
}
