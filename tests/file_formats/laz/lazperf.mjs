// Test-time tool: laz-perf (an independent LAZ implementation, WebAssembly) on our fixtures.
//   node lazperf.mjs decode IN.laz OUT.las   the same file as LAS: header and VLRs as they are
//                                            (the compression bits of the point format cleared),
//                                            then the points laz-perf decodes
//   node lazperf.mjs decode-all DIR OUT       every DIR/NAME.laz as OUT/NAME.las, but those with a
//                                            DIR/NAME.las beside them (laz-perf does not read
//                                            LASzip's item version 1 or 4, nor compressor 1: those
//                                            fixtures carry the LAS that LASzip wrote)
//   node lazperf.mjs bench IN.laz [SECONDS]  decode speed: whole-file decodes for about SECONDS (one
//                                            thread), one JSON line: points per second of wall
//                                            time and of the process's CPU time
import { existsSync, mkdirSync, readdirSync, readFileSync, writeFileSync, renameSync } from "node:fs";
import { basename, join } from "node:path";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const { createLazPerf } = require("laz-perf");

/// Decodes every point of `laz` (a Buffer); calls onPoint(heap view) per point. Returns the count.
async function decodeAll(LazPerf, laz, onPoint) {
  const filePtr = LazPerf._malloc(laz.length);
  LazPerf.HEAPU8.set(laz, filePtr);
  const reader = new LazPerf.LASZip();
  try {
    reader.open(filePtr, laz.length);
    const count = reader.getCount();
    const length = reader.getPointLength();
    const pointPtr = LazPerf._malloc(length);
    for (let i = 0; i < count; ++i) {
      reader.getPoint(pointPtr);
      if (onPoint) onPoint(LazPerf.HEAPU8.subarray(pointPtr, pointPtr + length), i);
    }
    LazPerf._free(pointPtr);
    return { count, length };
  } finally {
    reader.delete();
    LazPerf._free(filePtr);
  }
}

async function decode(inPath, outPath, LazPerf) {
  const laz = readFileSync(inPath);
  const pointOffset = laz.readUInt32LE(96);
  const recordLength = laz.readUInt16LE(105);
  const header = Buffer.from(laz.subarray(0, pointOffset));
  header[104] &= 0x3f;  // no longer compressed
  const chunks = [header];
  const { count, length } = await decodeAll(LazPerf, laz, (record) => chunks.push(Buffer.from(record)));
  if (length !== recordLength) throw new Error(`${inPath}: laz-perf's record is ${length} bytes, the header's ${recordLength}`);
  writeFileSync(outPath + ".tmp", Buffer.concat(chunks));
  renameSync(outPath + ".tmp", outPath);
  console.log(`${basename(inPath)}: ${count} points -> ${outPath}`);
}

async function decodeFolder(dir, out) {
  mkdirSync(out, { recursive: true });
  const LazPerf = await createLazPerf();
  for (const name of readdirSync(dir).filter((f) => f.endsWith(".laz")).sort()) {
    const stem = name.slice(0, -4);
    if (existsSync(join(dir, stem + ".las"))) continue;
    await decode(join(dir, name), join(out, stem + ".las"), LazPerf);
  }
}

async function bench(inPath, seconds) {
  const LazPerf = await createLazPerf();
  const laz = readFileSync(inPath);
  await decodeAll(LazPerf, laz);  // warm-up (JIT, WebAssembly tier-up)
  let runs = 0, points = 0;
  const cpu0 = process.cpuUsage();
  const start = process.hrtime.bigint();
  let elapsed = 0;
  while (elapsed < seconds || runs < 3) {
    points = (await decodeAll(LazPerf, laz)).count;
    ++runs;
    elapsed = Number(process.hrtime.bigint() - start) / 1e9;
  }
  const cpu = process.cpuUsage(cpu0);
  const cpuSeconds = (cpu.user + cpu.system) / 1e6;  // a shared machine lends less than the wall time
  console.log(JSON.stringify({ decoder: "laz-perf 0.0.7 (node " + process.version + ", wasm)", file: basename(inPath),
                               points, runs, wall_s: elapsed, cpu_s: cpuSeconds,
                               points_per_s: (points * runs) / elapsed, points_per_cpu_s: (points * runs) / cpuSeconds }));
}

const [command, ...args] = process.argv.slice(2);
if (command === "decode" && args.length === 2) {
  await decode(args[0], args[1], await createLazPerf());
} else if (command === "decode-all" && args.length === 2) {
  await decodeFolder(args[0], args[1]);
} else if (command === "bench" && args.length >= 1) {
  await bench(args[0], Number(args[1] ?? 3));
} else {
  console.error("usage: node lazperf.mjs decode IN.laz OUT.las | decode-all DIR OUT | bench IN.laz [SECONDS]");
  process.exit(2);
}
