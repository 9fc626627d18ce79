#!/usr/bin/env node
// The checker refuses damaged files (docs/mcap.md): from a good run.mcap it writes damaged
// copies and runs check.js on each; each must exit 1 with the reason its damage causes, and
// the good file must pass. The damage, and which reader catches it:
//   truncated     the last 30 bytes cut: McapStreamReader never reaches the footer and magic
//   bad-magic     the first byte changed: McapStreamReader refuses the magic
//   summary-byte  a byte of the summary flipped: McapIndexedReader's summary CRC
//   payload-byte  the last byte of the first record with messages flipped (a Chunk's records,
//                 or a Message): the chunk's CRC (McapStreamReader) or the data section's CRC
//   length        that record's length +3: the records no longer frame the file
// Usage: node corrupt_test.js GOOD.mcap [--sim]
"use strict";
const fs = require("fs");
const os = require("os");
const path = require("path");
const { spawnSync } = require("child_process");

const good = process.argv[2];
const extra = process.argv.slice(3);
const bytes = fs.readFileSync(good);
const check = path.join(__dirname, "check.js");
const dir = fs.mkdtempSync(path.join(os.tmpdir(), "mcap-corrupt-"));

function run(file) {
  const r = spawnSync(process.execPath, [check, file, ...extra], { encoding: "utf8" });
  return { status: r.status, stderr: r.stderr };
}

// The offset and content length of the first Chunk (0x06) or Message (0x05) record.
function firstMessages() {
  let at = 8;
  while (bytes[at] !== 0x06 && bytes[at] !== 0x05) at += 9 + Number(bytes.readBigUInt64LE(at + 1));
  return { at, len: Number(bytes.readBigUInt64LE(at + 1)) };
}

const footerAt = bytes.length - 8 - 29; // Footer: opcode, length, 20 bytes; then the magic
const summaryStart = Number(bytes.readBigUInt64LE(footerAt + 9));
const r100 = firstMessages();
const cases = [
  ["truncated", (b) => b.subarray(0, b.length - 30), "ends early"],
  ["bad-magic", (b) => { b[0] = 0x88; return b; }, "McapStreamReader"],
  ["summary-byte", (b) => { b[summaryStart + 20] ^= 0xff; return b; }, "summary CRC"],
  ["payload-byte", (b) => { b[r100.at + 9 + r100.len - 1] ^= 0xff; return b; }, "CRC"],
  ["length", (b) => { b.writeBigUInt64LE(BigInt(r100.len + 3), r100.at + 1); return b; }, "refused"],
];

let failed = 0;
const base = run(good);
if (base.status !== 0) {
  console.log(`FAIL good file refused: ${base.stderr.trim()}`);
  failed += 1;
} else console.log("ok   good file passes");
for (const [name, damage, reason] of cases) {
  const file = path.join(dir, `${name}.mcap`);
  fs.writeFileSync(file, damage(Buffer.from(bytes)));
  const r = run(file);
  const ok = r.status === 1 && r.stderr.includes(reason);
  console.log(`${ok ? "ok  " : "FAIL"} ${name}: exit ${r.status}: ${r.stderr.trim()}`);
  if (!ok) failed += 1;
}
fs.rmSync(dir, { recursive: true, force: true });
console.log(`${cases.length + 1 - failed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
