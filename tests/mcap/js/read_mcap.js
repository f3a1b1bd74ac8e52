// Reads an MCAP file with Foxglove's own readers and prints what they see as one JSON object:
//   node read_mcap.js FILE
// @mcap/core's McapIndexedReader (summary, chunk indexes, statistics, messages through the
// indexes, CRCs checked) and McapStreamReader (every record in file order, CRCs checked);
// @foxglove/rosmsg + @foxglove/rosmsg2-serialization decode ros2msg channels, and
// @foxglove/omgidl-parser + @foxglove/omgidl-serialization decode omgidl channels.
// The C++ test (tests/mcap/mcap_record_test.cpp) checks the fields. A message that does not
// decode gets "decodeError"; a schema that does not parse goes to "errors".
"use strict";
const fs = require("fs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { parse: parseRosMsg } = require("@foxglove/rosmsg");
const { MessageReader: Ros2Reader } = require("@foxglove/rosmsg2-serialization");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader: IdlReader } = require("@foxglove/omgidl-serialization");

// An IReadable over node's fs: what McapIndexedReader reads the file through.
function fileReadable(path) {
  const fd = fs.openSync(path, "r");
  return {
    size: async () => BigInt(fs.fstatSync(fd).size),
    read: async (offset, size) => {
      const buf = Buffer.alloc(Number(size));
      const n = fs.readSync(fd, buf, 0, Number(size), Number(offset));
      if (n !== Number(size)) throw new Error(`short read at ${offset}: ${n} of ${size}`);
      return new Uint8Array(buf.buffer, buf.byteOffset, n);
    },
  };
}

// Decoded values as JSON: 64-bit integers as strings, byte and number arrays as their length and
// first values (images are large).
function plain(v) {
  if (typeof v === "bigint") return v.toString();
  if (ArrayBuffer.isView(v)) return { length: v.length, head: Array.from(v.slice(0, 8), (x) => plain(x)) };
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
}

function decoderFor(channel, schema) {
  if (channel.messageEncoding !== "cdr" || !schema) return undefined;
  const text = new TextDecoder().decode(schema.data);
  if (schema.encoding === "ros2msg") {
    const reader = new Ros2Reader(parseRosMsg(text, { ros2: true }));
    // unreadBytes: what the decoder left of the buffer, to compare with the padding the
    // encapsulation header declares (the low 2 bits of its options).
    return (data) => ({ value: reader.readMessage(data), unread: data.length - reader.lastReadByteLength() });
  }
  if (schema.encoding === "omgidl") {
    const reader = new IdlReader(schema.name, parseIDL(text));
    return (data) => ({ value: reader.readMessage(data), unread: undefined });
  }
  return undefined;
}

async function main() {
  const path = process.argv[2];
  const out = { errors: [] };
  const reader = await McapIndexedReader.Initialize({ readable: fileReadable(path) });
  out.header = reader.header;
  const s = reader.statistics;
  out.statistics = s && {
    messageCount: Number(s.messageCount),
    schemaCount: s.schemaCount,
    channelCount: s.channelCount,
    chunkCount: s.chunkCount,
    messageStartTime: s.messageStartTime.toString(),
    messageEndTime: s.messageEndTime.toString(),
    channelMessageCounts: Object.fromEntries([...s.channelMessageCounts].map(([k, v]) => [k, Number(v)])),
  };
  out.chunkIndexes = reader.chunkIndexes.length;
  out.summaryOffsetOpcodes = [...reader.summaryOffsetsByOpcode.keys()];
  out.channels = [...reader.channelsById.values()].map((c) => {
    const schema = reader.schemasById.get(c.schemaId);
    return {
      id: c.id,
      topic: c.topic,
      messageEncoding: c.messageEncoding,
      schemaName: schema && schema.name,
      schemaEncoding: schema && schema.encoding,
      metadata: Object.fromEntries(c.metadata),
    };
  });
  const decoders = new Map();
  for (const c of reader.channelsById.values()) {
    try {
      decoders.set(c.id, decoderFor(c, reader.schemasById.get(c.schemaId)));
    } catch (e) {
      out.errors.push(`schema of ${c.topic}: ${e.message}`);
    }
  }
  out.messages = [];
  for await (const m of reader.readMessages({ validateCrcs: true })) {
    const c = reader.channelsById.get(m.channelId);
    const item = { topic: c.topic, sequence: m.sequence, logTime: m.logTime.toString(), publishTime: m.publishTime.toString(), size: m.data.length };
    const decode = decoders.get(m.channelId);
    if (decode) {
      try {
        const { value, unread } = decode(m.data);
        item.decoded = plain(value);
        if (unread !== undefined) item.unreadBytes = unread;
        item.declaredPadding = m.data.length >= 4 ? m.data[3] & 3 : undefined;
      } catch (e) {
        item.decodeError = e.message;
      }
    }
    out.messages.push(item);
  }

  // The whole file once more, record by record, as a streaming reader (and Foxglove's linear
  // loading) sees it, every CRC checked.
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(fs.readFileSync(path));
  const counts = {};
  for (let r; (r = stream.nextRecord()); ) counts[r.type] = (counts[r.type] || 0) + 1;
  out.streamRecords = counts;
  out.streamDone = stream.done();
  process.stdout.write(JSON.stringify(out) + "\n");
}

main().catch((e) => {
  process.stdout.write(JSON.stringify({ fatal: String(e && e.stack ? e.stack : e) }) + "\n");
  process.exit(1);
});
