// The editor in a real headless Chromium: serves the trunk bundle on 127.0.0.1, opens it and
// checks that the canvas draws the editor, that nothing panics or logs an error, that a key
// press (space: play) changes what is drawn, and that the wasm build samples the same bits as
// the native `primos sample` (the page's ?selftest output), and that ?open=PATH opens a session
// served next to the page (the example dist/ ships, a lab's, a missing one); and prints the page's
// frame times, the built-in set and mocap_walk playing, beside the native ones.
//
// usage: node browser.mjs DIST_DIR PRIMOS_BINARY OUT_DIR
// Screenshots and the compared files land in OUT_DIR.

import { chromium } from "playwright-core";
import { execFileSync } from "node:child_process";
import { createServer } from "node:http";
import { cpSync, mkdirSync, readFileSync, readdirSync, writeFileSync, existsSync, statSync } from "node:fs";
import { dirname, extname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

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

// dist/ at the root, and OUT_DIR/lab under /lab/: files a lab hosts next to the editor
const labDir = join(out, "lab");
mkdirSync(labDir, { recursive: true });

function serve() {
  const server = createServer((req, res) => {
    const path = decodeURIComponent(new URL(req.url, "http://x").pathname);
    const root = path.startsWith("/lab/") ? out : dist;
    let file = join(root, path);
    if (!file.startsWith(root)) {
      res.writeHead(403).end();
      return;
    }
    if (existsSync(file) && statSync(file).isDirectory()) file = join(file, "index.html");
    if (!existsSync(file)) {
      res.writeHead(path === "/favicon.ico" ? 204 : 404).end();
      return;
    }
    // cross-origin isolated (COOP + COEP): the page's performance.now() then ticks in 5 µs
    // steps, not 100 µs, so that a frame of ~1 ms is timed to a few per cent
    res.writeHead(200, {
      "content-type": TYPES[extname(file)] ?? "application/octet-stream",
      "cross-origin-opener-policy": "same-origin",
      "cross-origin-embedder-policy": "require-corp",
    });
    res.end(readFileSync(file));
  });
  return new Promise((ok) => server.listen(0, "127.0.0.1", () => ok(server)));
}

// A GIF's size and each frame's compressed image data (frames that differ in pixels differ
// here too: one global palette, the same encoder), parsed by hand from the GIF89a layout.
function readGif(b) {
  if (b.toString("latin1", 0, 6) !== "GIF89a") return { width: 0, height: 0, frames: [] };
  const width = b.readUInt16LE(6), height = b.readUInt16LE(8);
  let i = 13 + (b[10] & 0x80 ? 3 << ((b[10] & 7) + 1) : 0);
  const subBlocks = () => {
    const parts = [];
    while (b[i] !== 0) { parts.push(b.subarray(i + 1, i + 1 + b[i])); i += 1 + b[i]; }
    i += 1;
    return Buffer.concat(parts);
  };
  const frames = [];
  while (i < b.length && b[i] !== 0x3b) {
    if (b[i] === 0x21) { i += 2; subBlocks(); }
    else if (b[i] === 0x2c) {
      const flags = b[i + 9];
      i += 10 + (flags & 0x80 ? 3 << ((flags & 7) + 1) : 0) + 1;
      frames.push(subBlocks());
    } else break;
  }
  return { width, height, frames };
}

const failures = [];
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
}

// Screenshots are decoded and compared inside a page of their own, so only numbers cross over.
async function imageLab(browser) {
  const lab = await browser.newPage();
  await lab.evaluate(() => {
    window.decode = async (b64) => {
      const img = new Image();
      img.src = "data:image/png;base64," + b64;
      await img.decode();
      const c = document.createElement("canvas");
      c.width = img.width;
      c.height = img.height;
      const g = c.getContext("2d");
      g.drawImage(img, 0, 0);
      return g.getImageData(0, 0, c.width, c.height).data;
    };
  });
  return {
    // distinct colours, and the share of pixels off the most common one (the background)
    async stats(png) {
      return lab.evaluate(async (b64) => {
        const d = await window.decode(b64);
        const counts = new Map();
        for (let i = 0; i < d.length; i += 4) {
          const k = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2];
          counts.set(k, (counts.get(k) ?? 0) + 1);
        }
        let top = 0;
        for (const v of counts.values()) top = Math.max(top, v);
        return { colors: counts.size, covered: 1 - top / (d.length / 4) };
      }, png.toString("base64"));
    },
    // pixels that clearly differ between two screenshots of the same size
    async differing(pngA, pngB) {
      return lab.evaluate(async ([a64, b64]) => {
        const [a, b] = [await window.decode(a64), await window.decode(b64)];
        let n = 0;
        for (let i = 0; i < a.length; i += 4) {
          const d = Math.abs(a[i] - b[i]) + Math.abs(a[i + 1] - b[i + 1]) + Math.abs(a[i + 2] - b[i + 2]);
          if (d > 30) n++;
        }
        return n;
      }, [pngA.toString("base64"), pngB.toString("base64")]);
    },
  };
}

const server = await serve();
const origin = `http://127.0.0.1:${server.address().port}`;
const url = `${origin}/?selftest`;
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
    // software WebGL (SwiftShader) without a GPU: newer Chromium wants it asked for
    "--enable-unsafe-swiftshader",
  ],
});
let code = 0;
try {
  const lab = await imageLab(browser);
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
  const a = await lab.stats(first);
  check(a.colors > 200, `the canvas draws the editor: ${a.colors} colours`);
  check(a.covered > 0.05, `not a blank page: ${(100 * a.covered).toFixed(1)}% off the background`);

  // one real interaction: focus the canvas, press space (play), and the drawing changes
  await page.evaluate(() => document.getElementById("primos").focus());
  await page.keyboard.press("Space");
  await page.waitForTimeout(1500);
  const second = await page.screenshot({ path: join(out, "editor_playing.png") });
  const changed = await lab.differing(first, second);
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
  check(
    (await lab.differing(second, third)) > 2000,
    "the plots show the dropped demonstrations",
  );

  // settings persist in local storage: eframe saves every 5 s, during a frame, so keep the
  // pointer moving over the canvas until it has
  const saved = (async () => {
    for (let i = 0; i < 40; i++) {
      const v = await page.evaluate(() => window.localStorage.getItem("app") ?? "");
      if (v.includes("sample_count")) return v;
      await page.mouse.move(1000 + (i % 2) * 20, 600);
      await page.waitForTimeout(500);
    }
    return "";
  })();
  const stored = await saved;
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
  // end-effector via-points and limits in wasm against the native primos sample --urdf: the
  // forward kinematics use the platform's sin/cos, so numbers agree closely, not bit for bit
  const task = await page.textContent("#selftest-task");
  check(Boolean(task), "the page wrote its task-space self-test");
  if (task && model) {
    execFileSync(primos, [
      "sample", join(out, "model.json"),
      "--urdf", resolve("assets/panda_primitive.urdf"),
      "--via-ee", "phase=0.6,x=0.57,y=0,z=0.37",
      "--count", "5", "--seed", "7", "--steps", "100", "--duration", "5", "--within-limits",
      "-o", join(out, "task_native.json"),
    ]);
    writeFileSync(join(out, "task_wasm.json"), task);
    const native = JSON.parse(readFileSync(join(out, "task_native.json"), "utf8"));
    const wasm = JSON.parse(task);
    const near = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));
    const via = wasm.via_ee?.[0];
    const sameVia = via && near(via.distance, native.via_ee[0].distance) &&
      via.position.every((x, i) => near(x, native.via_ee[0].position[i]));
    const sameQ = wasm.trajectories.length === native.trajectories.length &&
      wasm.trajectories.every((t, i) => t.name === native.trajectories[i].name &&
        t.q.every((row, k) => row.every((x, d) => near(x, native.trajectories[i].q[k][d]))));
    check(Boolean(sameVia && sameQ && wasm.sampling.attempts === native.sampling.attempts),
      `wasm and native condition on an end-effector target alike (${via ? (1000 * via.distance).toFixed(3) : "?"} mm from it, ` +
      `${wasm.sampling?.accepted} of ${wasm.sampling?.attempts} draws within the limits)`);
  }
  // the demonstration inspector in wasm against the native primos eval --per-demo
  const demos = await page.textContent("#selftest-demos");
  const perDemo = await page.textContent("#selftest-per-demo");
  check(Boolean(demos && perDemo), "the page wrote its per-demonstration table");
  if (demos && perDemo) {
    writeFileSync(join(out, "demos.json"), demos);
    const native = JSON.parse(execFileSync(primos, ["eval", join(out, "demos.json"), "--per-demo"], { encoding: "utf8" }));
    const wasm = JSON.parse(perDemo);
    const close = (a, b) => (a === null && b === null) || Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));
    const rows = wasm.per_demo ?? [];
    const same = rows.length === native.per_demo.length && rows.length > 0 && rows.every((r, i) => {
      const n = native.per_demo[i];
      return r.name === n.name && r.outlier === n.outlier &&
        ["nrmse", "loo_nrmse", "score", "mahalanobis"].every((k) => close(r[k], n[k]));
    });
    check(same, `wasm and native per-demonstration errors agree (${rows.length} demonstrations)`);
  }
  // File → Export recording (GIF) in the browser: frames rendered on the page's device and read
  // back at later frames, then a download (window.primosRecord is the ?selftest hook for it)
  const duration = JSON.parse(await page.textContent("#selftest-state")).duration;
  const startedRecording = Date.now();
  const [recording] = await Promise.all([
    page.waitForEvent("download", { timeout: 180000 }),
    page.evaluate(() => window.primosRecord()),
  ]);
  const gifPath = join(out, "recording.gif");
  await recording.saveAs(gifPath);
  const seconds = ((Date.now() - startedRecording) / 1000).toFixed(1);
  const gif = readGif(readFileSync(gifPath));
  const expected = Math.floor(duration * 30 + 1e-9) + 1;
  const middle = gif.frames[Math.floor(gif.frames.length / 2)];
  check(recording.suggestedFilename() === "recording.gif" && gif.width === 640 &&
    gif.frames.length === expected && gif.frames.length > 1 && !gif.frames[0].equals(middle),
    `the page records a GIF: ${gif.frames.length} frames (${expected} for ${duration} s at 30 fps) ` +
    `of ${gif.width}×${gif.height}, first and middle differ, in ${seconds} s`);

  // sharing by link: index.html?open=PATH opens a file served next to the page
  const openLink = async (path) => {
    const p = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    const errors = [];
    p.on("pageerror", (e) => errors.push(e.message));
    await p.goto(`${origin}/index.html?selftest&open=${encodeURIComponent(path)}`);
    await p.waitForSelector("#selftest-state", { state: "attached", timeout: 120000 });
    const state = JSON.parse(await p.textContent("#selftest-state"));
    await p.waitForFunction((n) => document.title.includes(n), state.name, { timeout: 10000 })
      .catch(() => {});
    const title = await p.title();
    await p.close();
    return { state, title, errors };
  };
  const examplePath = join(dist, "examples/pouring.session.json");
  check(existsSync(examplePath), "dist/ ships the example session");
  const example = JSON.parse(readFileSync(examplePath, "utf8"));
  const shipped = await openLink("examples/pouring.session.json");
  check(shipped.state.message === null && shipped.state.vias === 1 && shipped.errors.length === 0,
    `?open=examples/pouring.session.json opens the example (${shipped.state.vias} via-point, ` +
    `message: ${shipped.state.message})`);
  // a lab's session: the example with a slider moved and a name of its own
  example.name = "lab pouring run";
  example.state.sliders[0] = 0.8;
  const sessionFile = join(labDir, "run.session.json");
  writeFileSync(sessionFile, JSON.stringify(example, null, 1));
  const shared = await openLink("lab/run.session.json");
  check(shared.state.message === null && shared.state.name === "lab pouring run" &&
    shared.title.includes("lab pouring run") && shared.state.vias === 1,
    `?open=lab/run.session.json shows the session: title "${shared.title}", ${shared.state.vias} via-point`);
  check(String(shared.state.link).endsWith("/index.html?open=lab%2Frun.session.json"),
    `Copy link gives ${shared.state.link}`);
  const page_t = JSON.parse(shared.state.trajectories);
  writeFileSync(join(out, "link_wasm.json"), shared.state.trajectories);
  const via = example.state.vias[0];
  const spec = `z=${via.phase},` + via.values.map(([d, v]) => `${page_t.dofs[d]}=${v}`).join(",") +
    `,var=${via.variance}`;
  const grid = ["--steps", "100", "--duration", String(shared.state.duration)];
  execFileSync(primos, ["sample", sessionFile, "--via", spec, ...grid, "-o", join(out, "link_mean.json")]);
  const current = page_t.trajectories.find((t) => t.name === "current");
  execFileSync(primos, ["sample", sessionFile, "--alpha", current.alpha.join(","), ...grid,
    "-o", join(out, "link_current.json")]);
  const nativeMean = JSON.parse(readFileSync(join(out, "link_mean.json"), "utf8")).trajectories[0];
  const nativeCurrent = JSON.parse(readFileSync(join(out, "link_current.json"), "utf8")).trajectories[0];
  const pageMean = page_t.trajectories.find((t) => t.name === "conditioned_mean");
  const diff = (a, b) => Math.max(...a.q.flatMap((row, k) => row.map((x, d) => Math.abs(x - b.q[k][d]))));
  const [dMean, dCurrent] = [diff(pageMean, nativeMean), diff(current, nativeCurrent)];
  check(dMean <= 1e-9 && dCurrent <= 1e-9,
    `the linked session's trajectories are native primos sample's on that session ` +
    `(largest difference: conditioned mean ${dMean}, current ${dCurrent})`);
  // SPEC §11 in the browser: a LeRobot set by its meta/info.json (the page fetches the files the
  // metadata names) and a ROS 2 bag (lz4 chunks), as a lab serves them (web/test/fixtures)
  cpSync(join(dirname(fileURLToPath(import.meta.url)), "fixtures"), labDir, { recursive: true });
  const nativeEval = (path) =>
    JSON.parse(execFileSync(primos, ["eval", join(labDir, path), "--per-demo"], { encoding: "utf8" }));
  const lerobot = await openLink("lab/so101_pick/meta/info.json");
  const lerobotT = JSON.parse(lerobot.state.trajectories);
  const lerobotNative = nativeEval("so101_pick");
  // the set's robot_type fixes its units, and the page says so as natively (nothing else)
  const unitsNote = (m) => typeof m === "string" && (m.startsWith("units from robot_type so101_follower: range") && !m.includes("\n"));
  check(unitsNote(lerobot.state.message) && lerobot.state.name.includes("so101_pick") &&
    lerobotT.dofs.join(",") === "shoulder_pan.pos,elbow_flex.pos,gripper.pos" &&
    lerobotNative.demos === 4 && lerobotNative.per_demo[1].task === "place",
    `?open=lab/so101_pick/meta/info.json opens the LeRobot set (${lerobotT.dofs.length} DoFs; ` +
    `native: ${lerobotNative.demos} episodes, message: ${lerobot.state.message})`);
  const bag = await openLink("lab/take.mcap");
  const bagT = JSON.parse(bag.state.trajectories);
  check(bag.state.message === null && bagT.dofs.join(",") === "j1,j2" && nativeEval("take.mcap").demos === 1,
    `?open=lab/take.mcap opens the ROS 2 bag (lz4 chunks): DoFs ${bagT.dofs.join(", ")}`);
  const missing = await openLink("lab/missing.json");
  check(String(missing.state.message).includes(`${origin}/lab/missing.json: HTTP 404`) &&
    missing.state.name === "built-in pouring set",
    `a missing file is reported and the session stays: "${missing.state.message}"`);
  // frame times: the page's requestAnimationFrame intervals and the editor's own CPU time per
  // frame (its ui, timed inside the page: window.primosFrames), playing, for the built-in set and
  // for mocap_walk dropped with 50 samples; beside the native time of the same frames on this
  // machine (the editor bench's "wasm twin", which web/test/run runs first). Printed, not held
  // to a threshold: SwiftShader paints slowly, and a shared machine's times wander.
  const quantile = (xs, q) => {
    const s = [...xs].sort((a, b) => a - b);
    return s.length ? s[Math.min(s.length - 1, Math.floor(q * s.length))] : NaN;
  };
  const twin = (name) => {
    const f = resolve("target/criterion/wasm twin", name, "new/estimates.json");
    return existsSync(f) ? JSON.parse(readFileSync(f, "utf8")).median.point_estimate / 1e6 : null;
  };
  const timing = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  timing.on("pageerror", (e) => problems.push(`page error (frame times): ${e.message}`));
  timing.on("console", (m) => {
    if (m.type() === "error") problems.push(`console (frame times): ${m.text()}`);
  });
  await timing.goto(url);
  await timing.waitForFunction(() => typeof window.primosFrames === "function", null, { timeout: 120000 });
  const frames = async () => JSON.parse(await timing.evaluate(() => window.primosFrames()));
  // the page's clock, which times every frame below
  const clock = await timing.evaluate(() => ({
    isolated: globalThis.crossOriginIsolated === true,
    // the clock's step: the smallest nonzero difference of successive readings
    step: (() => {
      let step = Infinity;
      for (let i = 0, last = performance.now(); i < 20000; i++) {
        const now = performance.now();
        if (now > last) step = Math.min(step, now - last);
        last = now;
      }
      return step;
    })(),
  }));
  check(clock.isolated && clock.step <= 0.02,
    `the timing page is cross-origin isolated, its clock fine (${(1000 * clock.step).toFixed(1)} µs a step)`);
  const [BLOCKS, PER_BLOCK] = [7, 100];
  const measure = async (label) => {
    await frames(); // the frames before are not this case's
    const raf = await timing.evaluate((ms) => new Promise((done) => {
      const intervals = [];
      let last = null;
      const end = performance.now() + ms;
      const tick = (now) => {
        if (last !== null) intervals.push(now - last);
        last = now;
        if (now < end) requestAnimationFrame(tick);
        else done(intervals);
      };
      requestAnimationFrame(tick);
    }), 8000);
    const f = await frames();
    const ui = quantile(f.ui_ms, 0.5);
    // the same frames headless in the page, back to back (the native twin's frames): the editor's
    // work alone, without the page's painting on the same cores. All in one call, so that no
    // frame of the page is painted in between: first 3 s of the same frames, discarded, as
    // criterion warms up (meanwhile SwiftShader finishes the frames the page handed it, ~0.3 s
    // each on both cores, and V8 compiles the hot wasm functions anew, optimised, in the
    // background), then BLOCKS blocks of PER_BLOCK frames, each block's mean set beside
    // criterion's median of the native samples' means (the median of the blocks' means: a block
    // the shared machine slowed does not move it)
    const blocks = await timing.evaluate(([count, each]) => {
      const start = performance.now();
      while (performance.now() - start < 3000) window.primosUiBench(20);
      return Array.from({ length: count }, () => JSON.parse(window.primosUiBench(each)).ui_ms);
    }, [BLOCKS, PER_BLOCK]);
    const all = blocks.flat();
    const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
    const alone = quantile(blocks.map(mean), 0.5);
    const native = twin(label);
    const ratio = (x) => native === null ? "" : `, wasm/native ${(x / native).toFixed(2)}`;
    // while playing, SwiftShader paints the page's frames on the same two cores: not the same work
    const painting = (x) => native === null ? "" : `, ${(x / native).toFixed(2)}× native with the painting`;
    console.log(`frame times, ${label} (${f.demos} demonstrations, ${f.dofs} DoFs, ${f.plotted} plots, ` +
      `${f.samples} samples): requestAnimationFrame intervals median ${quantile(raf, 0.5).toFixed(1)} ms, ` +
      `p95 ${quantile(raf, 0.95).toFixed(1)} ms (${raf.length}); the editor's ui in wasm while playing median ` +
      `${ui.toFixed(2)} ms, p95 ${quantile(f.ui_ms, 0.95).toFixed(2)} ms (${f.ui_ms.length} frames${painting(ui)}); ` +
      `headless in the page: the median of ${BLOCKS} blocks' means ${alone.toFixed(3)} ms (blocks ` +
      `${blocks.map((x) => mean(x).toFixed(3)).join(", ")}), a frame's median ${quantile(all, 0.5).toFixed(3)} ms, ` +
      `p95 ${quantile(all, 0.95).toFixed(3)} ms (${all.length} frames${ratio(alone)}; the page's clock ` +
      `${(1000 * clock.step).toFixed(1)} µs a step, ${clock.isolated ? "" : "not "}cross-origin isolated); ` +
      (native === null ? "native not measured (no target/criterion/wasm twin)"
        : `native (criterion median) ${native.toFixed(3)} ms`));
    check(all.length === BLOCKS * PER_BLOCK,
      `the page runs the editor's frames headless (${all.length} of ${BLOCKS * PER_BLOCK})`);
    return f;
  };
  await timing.evaluate(() => document.getElementById("primos").focus());
  await timing.keyboard.press("Space");
  const builtIn = await measure("built-in set playing");
  check(builtIn.playing && builtIn.ui_ms.length > 10,
    `the page times its frames while playing (${builtIn.ui_ms.length} frames of the built-in set)`);
  const walk = resolve("../shared/datasets/mocap_walk");
  if (existsSync(walk)) {
    const files = readdirSync(walk).filter((n) => n.endsWith(".csv")).sort()
      .map((n) => [n, readFileSync(join(walk, n), "utf8")]);
    const dropped = await timing.evaluateHandle((files) => {
      const dt = new DataTransfer();
      for (const [name, text] of files) dt.items.add(new File([text], name, { type: "text/csv" }));
      return dt;
    }, files);
    await timing.dispatchEvent("#primos", "dragover", { dataTransfer: dropped });
    await timing.dispatchEvent("#primos", "drop", { dataTransfer: dropped });
    await timing.waitForFunction((n) => document.title.includes(`${n} files`), files.length, { timeout: 60000 })
      .catch(() => {});
    await timing.evaluate(() => window.primosSamples(50));
    await timing.waitForTimeout(1500);
    if (!(await frames()).playing) await timing.keyboard.press("Space");
    await timing.waitForTimeout(500);
    const mocap = await measure("mocap_walk 50 samples playing");
    check(mocap.playing && mocap.demos === files.length && mocap.dofs === 62 && mocap.samples === 50 &&
      mocap.ui_ms.length > 10,
      `the page times mocap_walk dropped in, playing: ${mocap.demos} takes, ${mocap.dofs} DoFs, ` +
      `${mocap.samples} samples, ${mocap.ui_ms.length} frames`);
  } else {
    console.log("frame times of mocap_walk skipped: no ../shared/datasets/mocap_walk beside the checkout");
  }
  await timing.close();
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
