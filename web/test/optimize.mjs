// Shrinks trunk's bundle with wasm-opt -Oz from npm's binaryen (a current build: Debian's
// wasm-opt 108 is the one that broke the bundle, STACK.md) and puts the new file's hash in
// index.html's integrity attribute. Prints the sizes before and after, raw and gzipped.
//
//   node web/test/optimize.mjs dist
import { execFileSync } from "node:child_process";
import { createHash } from "node:crypto";
import { readdirSync, readFileSync, renameSync, writeFileSync } from "node:fs";
import { join, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import { gzipSync } from "node:zlib";

const dist = process.argv[2] ?? "dist";
const wasmName = readdirSync(dist).find((f) => f.endsWith(".wasm"));
if (!wasmName) throw new Error(`no .wasm in ${dist}`);
const wasm = join(dist, wasmName);
const here = dirname(fileURLToPath(import.meta.url));
const wasmOpt = join(here, "node_modules", "binaryen", "bin", "wasm-opt");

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
