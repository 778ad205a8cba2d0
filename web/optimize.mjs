// trunk's post-build hook (Trunk.toml): shrinks a release bundle with wasm-opt -Oz from npm's
// binaryen (a current build: Debian's wasm-opt 108 is the one that broke the bundle) and puts
// the new file's hash in index.html's integrity attribute, so that `trunk build --release`
// writes what a lab hosts and what the browser test checks. Prints the sizes before and after,
// raw and gzipped. binaryen is installed into web/node_modules on first use (npm ci, from
// web/package-lock.json). A debug build (`trunk serve`, `trunk build`) is left as it is.
//
//   node web/optimize.mjs [DIR]     (DIR: trunk's staging folder in the hook, else dist)
import { execFileSync } from "node:child_process";
import { createHash } from "node:crypto";
import { existsSync, readdirSync, readFileSync, renameSync, writeFileSync } from "node:fs";
import { join, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { gzipSync } from "node:zlib";

if (process.env.TRUNK_PROFILE && process.env.TRUNK_PROFILE !== "release") {
  console.log("web/optimize.mjs: a debug build, left unoptimised");
  process.exit(0);
}
const dist = process.argv[2] ?? process.env.TRUNK_STAGING_DIR ?? "dist";
const wasmName = readdirSync(dist).find((f) => f.endsWith(".wasm"));
if (!wasmName) throw new Error(`no .wasm in ${dist}`);
const wasm = join(dist, wasmName);
const here = dirname(fileURLToPath(import.meta.url));
const wasmOpt = join(here, "node_modules", "binaryen", "bin", "wasm-opt");
if (!existsSync(wasmOpt)) {
  console.log("web/optimize.mjs: installing binaryen into web/node_modules (npm ci)");
  const npm = process.platform === "win32" ? "npm.cmd" : "npm";
  execFileSync(npm, ["ci", "--prefix", here, "--no-audit", "--no-fund", "--silent"], { stdio: "inherit" });
}

const sri = (bytes) => "sha384-" + createHash("sha384").update(bytes).digest("base64");
const sizes = (bytes) => `${bytes.length} bytes raw, ${gzipSync(bytes, { level: 9 }).length} bytes gzipped`;

const before = readFileSync(wasm);
console.log(`bundle before wasm-opt: ${sizes(before)}`);
// the features rustc's wasm32-unknown-unknown target uses: wasm-opt may keep them, add none
const features = [
  "--enable-bulk-memory",
  "--enable-nontrapping-float-to-int",
  "--enable-sign-ext",
  "--enable-mutable-globals",
  "--enable-reference-types",
  "--enable-multivalue",
];
execFileSync(process.execPath, [wasmOpt, "-Oz", ...features, wasm, "-o", wasm + ".opt"], {
  stdio: "inherit",
});
renameSync(wasm + ".opt", wasm);
const after = readFileSync(wasm);
console.log(`bundle after wasm-opt -Oz: ${sizes(after)}`);

const index = join(dist, "index.html");
const html = readFileSync(index, "utf8");
if (!html.includes(sri(before))) throw new Error(`index.html has no integrity hash of ${wasmName}`);
writeFileSync(index, html.replace(sri(before), sri(after)));
