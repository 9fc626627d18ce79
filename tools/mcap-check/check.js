#!/usr/bin/env node
// Reads a canefollow run.mcap back with independent readers and checks it (docs/mcap.md):
//   - @mcap/core's McapStreamReader parses every record (magic, opcodes, lengths, the end);
//     McapIndexedReader reads the footer and summary (its CRC) and the Statistics, and,
//     for a chunked file, every message again through the chunk and message indexes;
//   - the data section's CRC (DataEnd) is recomputed with @foxglove/crc;
//   - every schema is ros2msg and parsed by @foxglove/rosmsg; every channel is cdr;
//   - every message is decoded by @foxglove/rosmsg2-serialization against its schema and
//     encoded again by its MessageWriter: the bytes must be the same; stamped messages carry
//     their log time; log times never go back on a channel; the Statistics match the counts.
//   - with --layout: every topic and message path the Foxglove layout names exists in the file.
// Usage: node check.js FILE [--sim] [--min-messages N] [--layout LAYOUT.json] [--json]
// Exit 0: the file passed; 1: it was refused (one line on stderr says why); 3: the npm
// packages are not installed (scripts/setup.sh).
"use strict";
const fs = require("fs");
let McapStreamReader, McapIndexedReader, parse, MessageReader, MessageWriter, crc32;
try {
  ({ McapStreamReader, McapIndexedReader } = require("@mcap/core"));
  ({ parse } = require("@foxglove/rosmsg"));
  ({ MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization"));
  ({ crc32 } = require("@foxglove/crc"));
} catch (e) {
  process.stderr.write(`mcap-check: the npm packages are missing (bash scripts/setup.sh installs them): ${e.message.split("\n")[0]}\n`);
  process.exit(3);
}

// The topics every canefollow recording has (docs/mcap.md), and the simulation's extra ones.
const REQUIRED = {
  "/tf": "tf2_msgs/msg/TFMessage",
  "/tf_static": "tf2_msgs/msg/TFMessage",
  "/person/pose": "geometry_msgs/msg/PoseStamped",
  "/person/twist": "geometry_msgs/msg/TwistStamped",
  "/tracking/error_self": "geometry_msgs/msg/Vector3Stamped",
  "/base/cmd_body": "geometry_msgs/msg/TwistStamped",
  "/wheels/command": "sensor_msgs/msg/JointState",
  "/wheels/measured": "sensor_msgs/msg/JointState",
  "/handle/wrench": "geometry_msgs/msg/WrenchStamped",
  "/detections": "visualization_msgs/msg/MarkerArray",
  "/rosout": "rcl_interfaces/msg/Log",
};
const REQUIRED_SIM = { "/tracking/error": "geometry_msgs/msg/Vector3Stamped" };

function fail(msg) {
  process.stderr.write(`mcap-check: refused: ${msg}\n`);
  process.exit(1);
}

function stampNs(msg) {
  const s = msg.header ? msg.header.stamp : msg.stamp;
  if (!s) return undefined;
  return BigInt(s.sec) * 1000000000n + BigInt(s.nanosec);
}

function equalBytes(a, b) {
  if (a.byteLength !== b.byteLength) return false;
  for (let i = 0; i < a.byteLength; ++i) if (a[i] !== b[i]) return false;
  return true;
}

async function main() {
  const args = process.argv.slice(2);
  const file = args.find((a, i) => !a.startsWith("--") && !["--min-messages", "--layout"].includes(args[i - 1]));
  const sim = args.includes("--sim");
  const asJson = args.includes("--json");
  const minAt = args.indexOf("--min-messages");
  const minMessages = minAt >= 0 ? Number(args[minAt + 1]) : 1;
  const layoutAt = args.indexOf("--layout");
  const layoutFile = layoutAt >= 0 ? args[layoutAt + 1] : undefined;
  if (!file) fail("usage: node check.js FILE [--sim] [--min-messages N] [--json]");
  const bytes = new Uint8Array(fs.readFileSync(file));

  // 1. Every record, in order, with the streaming reader.
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(bytes);
  const schemas = new Map(); // id -> {name, reader, writer}
  const channels = new Map(); // id -> {topic, schemaId, count, lastNs}
  const recordCounts = {};
  let dataEnd;
  let dataEndOffset;
  let messages = 0;
  let minNs;
  let maxNs;
  const pending = [];
  const samples = {}; // topic -> its first decoded message
  let offset = 8; // after the magic: the streaming reader's records follow in file order
  for (;;) {
    let rec;
    try {
      rec = stream.nextRecord();
    } catch (e) {
      fail(`@mcap/core McapStreamReader: ${e.message}`);
    }
    if (!rec) break;
    recordCounts[rec.type] = (recordCounts[rec.type] ?? 0) + 1;
    if (rec.type === "Schema") {
      if (rec.encoding !== "ros2msg") fail(`schema ${rec.name}: encoding ${rec.encoding}`);
      if (!schemas.has(rec.id)) {
        let defs;
        try {
          defs = parse(new TextDecoder().decode(rec.data), { ros2: true });
        } catch (e) {
          fail(`schema ${rec.name}: @foxglove/rosmsg: ${e.message}`);
        }
        schemas.set(rec.id, {
          name: rec.name,
          reader: new MessageReader(defs),
          writer: new MessageWriter(defs),
        });
      }
    } else if (rec.type === "Channel") {
      if (rec.messageEncoding !== "cdr") fail(`channel ${rec.topic}: encoding ${rec.messageEncoding}`);
      if (!schemas.has(rec.schemaId)) fail(`channel ${rec.topic}: no schema ${rec.schemaId} before it`);
      if (!channels.has(rec.id))
        channels.set(rec.id, { topic: rec.topic, schemaId: rec.schemaId, count: 0, lastNs: -1n });
    } else if (rec.type === "Message") {
      pending.push(rec); // decoded once the data section's CRC has been checked
    } else if (rec.type === "DataEnd") {
      dataEnd = rec;
      dataEndOffset = offset;
    }
    offset = bytes.byteLength - stream.bytesRemaining();
  }
  if (!stream.done()) fail(`@mcap/core McapStreamReader: the file ends early (${stream.bytesRemaining()} bytes unread, no footer and magic)`);
  if (!dataEnd) fail("no DataEnd record");

  // 2. The data section's CRC: every byte before the DataEnd record.
  if (dataEnd.dataSectionCrc !== 0) {
    const crc = crc32(bytes.subarray(0, dataEndOffset));
    if (crc !== dataEnd.dataSectionCrc) fail(`data section CRC ${crc} != DataEnd's ${dataEnd.dataSectionCrc}`);
  }

  // 3. Every message against its schema.
  for (const rec of pending) {
    const ch = channels.get(rec.channelId);
    if (!ch) fail(`message on unknown channel ${rec.channelId}`);
    const schema = schemas.get(ch.schemaId);
    let msg;
    try {
      msg = schema.reader.readMessage(rec.data);
    } catch (e) {
      fail(`${ch.topic} message ${ch.count}: decode as ${schema.name}: ${e.message}`);
    }
    const again = schema.writer.writeMessage(msg);
    if (!equalBytes(again, rec.data))
      fail(`${ch.topic} message ${ch.count}: re-encoded bytes differ (${again.byteLength} vs ${rec.data.byteLength})`);
    const t = rec.logTime;
    if (t < ch.lastNs) fail(`${ch.topic}: log time goes back at message ${ch.count}`);
    if (rec.sequence !== ch.count) fail(`${ch.topic}: sequence ${rec.sequence}, expected ${ch.count}`);
    const s = stampNs(msg);
    if (s !== undefined && ch.topic !== "/tf" && ch.topic !== "/tf_static" && s !== t)
      fail(`${ch.topic} message ${ch.count}: stamp ${s} is not the log time ${t}`);
    if (ch.topic === "/tf" || ch.topic === "/tf_static") {
      for (const tr of msg.transforms) {
        if (stampNs(tr) !== t) fail(`${ch.topic}: transform stamp is not the log time`);
        const v = [tr.transform.translation.x, tr.transform.translation.y, tr.transform.rotation.w];
        if (!v.every(Number.isFinite)) fail(`${ch.topic}: a non-finite transform ${tr.child_frame_id}`);
      }
    }
    if (!samples[ch.topic]) samples[ch.topic] = msg;
    ch.lastNs = t;
    ch.count += 1;
    messages += 1;
    if (minNs === undefined || t < minNs) minNs = t;
    if (maxNs === undefined || t > maxNs) maxNs = t;
  }

  // 4. Footer, summary and Statistics with the indexed reader.
  const readable = {
    size: async () => BigInt(bytes.byteLength),
    read: async (off, size) => bytes.subarray(Number(off), Number(off + size)),
  };
  let indexed;
  try {
    indexed = await McapIndexedReader.Initialize({ readable });
  } catch (e) {
    fail(`@mcap/core McapIndexedReader: ${e.message}`);
  }
  const st = indexed.statistics;
  if (!st) fail("no Statistics record in the summary");
  if (st.messageCount !== BigInt(messages)) fail(`Statistics: ${st.messageCount} messages, read ${messages}`);
  if (st.channelCount !== channels.size) fail(`Statistics: ${st.channelCount} channels, read ${channels.size}`);
  if (st.schemaCount !== schemas.size) fail(`Statistics: ${st.schemaCount} schemas, read ${schemas.size}`);
  if (messages > 0 && (st.messageStartTime !== minNs || st.messageEndTime !== maxNs))
    fail("Statistics: the time range differs from the messages'");
  for (const [id, ch] of channels) {
    if ((st.channelMessageCounts.get(id) ?? 0n) !== BigInt(ch.count))
      fail(`Statistics: ${ch.topic} count differs`);
    const summaryCh = indexed.channelsById.get(id);
    if (!summaryCh || summaryCh.topic !== ch.topic) fail(`summary: channel ${id} differs`);
  }

  // With chunk indexes: every message again through the index, in log time order.
  if (indexed.chunkIndexes.length > 0) {
    const counts = new Map();
    let last = -1n;
    let n = 0;
    try {
      for await (const m of indexed.readMessages()) {
        if (m.logTime < last) fail("McapIndexedReader: messages out of log time order");
        last = m.logTime;
        counts.set(m.channelId, (counts.get(m.channelId) ?? 0) + 1);
        n += 1;
      }
    } catch (e) {
      fail(`@mcap/core McapIndexedReader: ${e.message}`);
    }
    if (n !== messages) fail(`McapIndexedReader: ${n} messages through the index, ${messages} in the file`);
    for (const [id, ch] of channels)
      if ((counts.get(id) ?? 0) !== ch.count) fail(`McapIndexedReader: ${ch.topic} count differs`);
  }

  // 5. The topics a canefollow run has.
  const byTopic = {};
  for (const ch of channels.values()) byTopic[ch.topic] = { type: schemas.get(ch.schemaId).name, messages: ch.count };
  const required = sim ? { ...REQUIRED, ...REQUIRED_SIM } : REQUIRED;
  for (const [topic, type] of Object.entries(required)) {
    if (!byTopic[topic]) fail(`no channel ${topic}`);
    if (byTopic[topic].type !== type) fail(`${topic} is ${byTopic[topic].type}, expected ${type}`);
    if (byTopic[topic].messages < 1) fail(`${topic} has no messages`);
  }
  if (!Object.keys(byTopic).some((t) => t.endsWith("/camera_info"))) fail("no camera_info channel");
  if (messages < minMessages) fail(`${messages} messages, expected at least ${minMessages}`);

  // 6. The Foxglove layout's topics and message paths (tools/foxglove/canefollow-layout.json).
  if (layoutFile) {
    let layout;
    try {
      layout = JSON.parse(fs.readFileSync(layoutFile, "utf8"));
    } catch (e) {
      fail(`layout ${layoutFile}: ${e.message}`);
    }
    const resolve = (value) => {
      // "/topic.field.sub[2]": the longest known topic before a '.', then the fields.
      const topic = Object.keys(byTopic).filter((t) => value.startsWith(t + ".")).sort((a, b) => b.length - a.length)[0];
      if (!topic) fail(`layout: no topic for the path ${value}`);
      if (!sim && REQUIRED_SIM[topic]) return; // simulation-only topics
      let v = samples[topic];
      for (const part of value.slice(topic.length + 1).split(".")) {
        const m = /^([A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$/.exec(part);
        if (!m || v === undefined || !(m[1] in v)) fail(`layout: ${value}: no field ${part}`);
        v = v[m[1]];
        if (m[2] !== undefined) v = v[Number(m[2])];
      }
      if (typeof v !== "number") fail(`layout: ${value} is not a number`);
    };
    for (const [id, cfg] of Object.entries(layout.configById ?? {})) {
      if (id.startsWith("Plot!")) for (const p of cfg.paths ?? []) resolve(p.value);
      if (id.startsWith("3D!"))
        for (const topic of Object.keys(cfg.topics ?? {}))
          if (!byTopic[topic]) fail(`layout: 3D topic ${topic} is not in the file`);
      if (id.startsWith("RosOut!") && cfg.topicToRender && !byTopic[cfg.topicToRender])
        fail(`layout: log topic ${cfg.topicToRender} is not in the file`);
    }
  }

  const report = {
    file,
    records: recordCounts,
    chunks: indexed.chunkIndexes.length,
    messages,
    start_ns: String(minNs ?? 0n),
    end_ns: String(maxNs ?? 0n),
    topics: byTopic,
  };
  if (asJson) process.stdout.write(JSON.stringify(report, null, 2) + "\n");
  else {
    process.stdout.write(`mcap-check: ${file}: ok, ${messages} messages on ${channels.size} channels, ` +
      `${schemas.size} schemas, ${indexed.chunkIndexes.length} chunks (indexed), ` +
      `${Number((maxNs ?? 0n) - (minNs ?? 0n)) / 1e9} s\n`);
    for (const [t, v] of Object.entries(byTopic)) process.stdout.write(`  ${t} (${v.type}): ${v.messages}\n`);
  }
}

main().catch((e) => fail(e.stack ?? String(e)));
