// The editor in a real headless Chromium: serves the trunk bundle on 127.0.0.1, opens it and
// checks that the canvas draws the editor, that nothing panics or logs an error, that a key
// press (space: play) changes what is drawn, and that the wasm build samples the same bits as
// the native `primos sample` (the page's ?selftest output).
//
// usage: node browser.mjs DIST_DIR PRIMOS_BINARY OUT_DIR
// Screenshots and the compared files land in OUT_DIR.

import { chromium } from "playwright-core";
import { execFileSync } from "node:child_process";
import { createServer } from "node:http";
import { mkdirSync, readFileSync, writeFileSync, existsSync, statSync } from "node:fs";
import { extname, join, resolve } from "node:path";

const [distArg, primosArg, outArg] = process.argv.slice(2);
if (!distArg || !primosArg || !outArg) {
  console.error("usage: node browser.mjs DIST_DIR PRIMOS_BINARY OUT_DIR");
  process.exit(2);
}
const dist = resolve(distArg);
const primos = resolve(primosArg);
const out = resolve(outArg);
mkdirSync(out, { recursive: true });

const TYPES = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript",
  ".wasm": "application/wasm",
  ".css": "text/css",
  ".png": "image/png",
  ".json": "application/json",
};

function serve() {
  const server = createServer((req, res) => {
    const path = decodeURIComponent(new URL(req.url, "http://x").pathname);
    let file = join(dist, path);
    if (!file.startsWith(dist)) {
      res.writeHead(403).end();
      return;
    }
    if (existsSync(file) && statSync(file).isDirectory()) file = join(file, "index.html");
    if (!existsSync(file)) {
      res.writeHead(path === "/favicon.ico" ? 204 : 404).end();
      return;
    }
    res.writeHead(200, { "content-type": TYPES[extname(file)] ?? "application/octet-stream" });
    res.end(readFileSync(file));
  });
  return new Promise((ok) => server.listen(0, "127.0.0.1", () => ok(server)));
}

const failures = [];
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
}

// Pixel statistics of a PNG, decoded by the browser itself.
async function pixels(browser, png) {
  const page = await browser.newPage();
  const stats = await page.evaluate(async (b64) => {
    const img = new Image();
    img.src = "data:image/png;base64," + b64;
    await img.decode();
    const c = document.createElement("canvas");
    c.width = img.width;
    c.height = img.height;
    const g = c.getContext("2d");
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const counts = new Map();
    for (let i = 0; i < d.length; i += 4) {
      const k = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2];
      counts.set(k, (counts.get(k) ?? 0) + 1);
    }
    let top = 0;
    for (const v of counts.values()) top = Math.max(top, v);
    return { w: c.width, h: c.height, colors: counts.size, background: top, data: Array.from(d) };
  }, png.toString("base64"));
  await page.close();
  return stats;
}

function differing(a, b) {
  let n = 0;
  for (let i = 0; i < a.data.length; i += 4) {
    const dr = Math.abs(a.data[i] - b.data[i]);
    const dg = Math.abs(a.data[i + 1] - b.data[i + 1]);
    const db = Math.abs(a.data[i + 2] - b.data[i + 2]);
    if (dr + dg + db > 30) n++;
  }
  return n;
}

const server = await serve();
const url = `http://127.0.0.1:${server.address().port}/?selftest`;
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  args: [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
  ],
});
let code = 0;
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const problems = [];
  page.on("console", (m) => {
    if (m.type() === "error") problems.push(`console: ${m.text()}`);
  });
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  await page.goto(url);

  // the editor started: the status box is hidden (or says why it failed)
  await page.waitForFunction(
    () => {
      const s = document.getElementById("status");
      return s && (s.className.includes("hidden") || s.className.includes("failed"));
    },
    null,
    { timeout: 120000 },
  );
  const status = await page.evaluate(() => {
    const s = document.getElementById("status");
    return { cls: s.className, text: s.textContent.trim() };
  });
  check(status.cls.includes("hidden"), `the editor starts (status: ${status.text || "hidden"})`);
  await page.waitForTimeout(3000);

  const first = await page.screenshot({ path: join(out, "editor.png") });
  const a = await pixels(browser, first);
  const covered = 1 - a.background / (a.w * a.h);
  check(a.colors > 200, `the canvas draws the editor: ${a.colors} colours`);
  check(covered > 0.05, `not a blank page: ${(100 * covered).toFixed(1)}% off the background`);

  // one real interaction: focus the canvas, press space (play), and the drawing changes
  await page.evaluate(() => document.getElementById("primos").focus());
  await page.keyboard.press("Space");
  await page.waitForTimeout(1500);
  const second = await page.screenshot({ path: join(out, "editor_playing.png") });
  const b = await pixels(browser, second);
  const changed = differing(a, b);
  check(changed > 500, `space (play) changes what is drawn: ${changed} pixels`);
  await page.keyboard.press("Space");

  // export as a browser download: ctrl+E writes the trajectories file (SPEC §9)
  const [download] = await Promise.all([
    page.waitForEvent("download", { timeout: 20000 }),
    page.keyboard.press("Control+KeyE"),
  ]);
  const exported = join(out, "trajectories.json");
  await download.saveAs(exported);
  const doc = JSON.parse(readFileSync(exported, "utf8"));
  check(
    doc.format === "primos.trajectories" && doc.t.length === 200 && doc.dofs.length === 7,
    `ctrl+E downloads ${download.suggestedFilename()}: ${doc.trajectories?.length} trajectories`,
  );

  // drag & drop: two CSV files dropped on the canvas replace the demonstrations
  const csv = "t,shoulder,elbow\n0,0,1\n0.5,0.4,1.3\n1,0.1,0.8\n1.5,0,1\n";
  const transfer = await page.evaluateHandle((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], "walk_a.csv", { type: "text/csv" }));
    dt.items.add(new File([text.replace("0.4", "0.6")], "walk_b.csv", { type: "text/csv" }));
    return dt;
  }, csv);
  await page.dispatchEvent("#primos", "dragover", { dataTransfer: transfer });
  await page.dispatchEvent("#primos", "drop", { dataTransfer: transfer });
  await page.waitForFunction(() => document.title.includes("2 files"), null, { timeout: 20000 })
    .catch(() => {});
  const title = await page.title();
  check(title.includes("2 files"), `dropped files load: the title says "${title}"`);
  await page.waitForTimeout(1000);
  const third = await page.screenshot({ path: join(out, "editor_dropped.png") });
  const c = await pixels(browser, third);
  check(differing(b, c) > 2000, "the plots show the dropped demonstrations");

  // settings persist in local storage (eframe saves every few seconds)
  await page.waitForTimeout(6000);
  const stored = await page.evaluate(() => window.localStorage.getItem("app") ?? "");
  check(stored.includes("sample_count"), `settings are in local storage (${stored.length} bytes)`);

  // same seed, same samples: the wasm draw against the native primos
  const model = await page.textContent("#selftest-model");
  const wasmSamples = await page.textContent("#selftest-samples");
  check(Boolean(model && wasmSamples), "the page wrote its self-test");
  if (model && wasmSamples) {
    writeFileSync(join(out, "model.json"), model);
    writeFileSync(join(out, "samples_wasm.json"), wasmSamples);
    execFileSync(primos, [
      "sample", join(out, "model.json"),
      "--count", "5", "--seed", "7", "--steps", "100",
      "-o", join(out, "samples_native.json"),
    ]);
    const native = readFileSync(join(out, "samples_native.json"), "utf8");
    check(native.trim() === wasmSamples.trim(), "native and wasm sample identical trajectories");
  }
  check(problems.length === 0, `no panic or error in the console${problems.length ? ":\n  " + problems.join("\n  ") : ""}`);
} catch (e) {
  console.error(e);
  code = 1;
} finally {
  await browser.close();
  server.close();
}
if (failures.length > 0) code = 1;
console.log(code === 0 ? "browser test passed" : `browser test failed: ${failures.length} check(s)`);
process.exit(code);
