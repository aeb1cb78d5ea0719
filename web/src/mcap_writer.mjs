// SPDX-License-Identifier: MIT
// The MCAP writer of `halemu export mcap` (docs/tools.md): node mcap-writer.cjs OUT.mcap,
// reading halemu's message stream on stdin (NDJSON, one object per line):
//   {"metadata": {"name", "values": {...}}}
//   {"channel": {"id", "topic", "schema", "schema_json"?}}: schema "foxglove.X" is Foxglove's
//     well-known JSON schema of that name (@foxglove/schemas), else schema_json is the schema
//   {"c": channel id, "t": log time in ns, "m": the message (JSON)}
// Writes an indexed, chunked, zstd-compressed MCAP with @mcap/core (JSON message encoding,
// jsonschema schema encoding). Exit 0, or 1 with the reason on stderr.
import { McapWriter } from '@mcap/core';
import { FileHandleWritable } from '@mcap/nodejs';
import * as foxgloveSchemas from '@foxglove/schemas/jsonschema';
import * as zstd from '@foxglove/wasm-zstd';
import { open } from 'node:fs/promises';
import readline from 'node:readline';

const out = process.argv[2];
if (!out) {
  process.stderr.write('usage: mcap-writer OUT.mcap < stream.ndjson\n');
  process.exit(1);
}

async function main() {
  const encoder = new TextEncoder();
  await zstd.isLoaded;
  const handle = await open(out, 'w');
  const writer = new McapWriter({
    writable: new FileHandleWritable(handle),
    useChunks: true,
    chunkSize: 4 * 1024 * 1024,
    compressChunk: (data) => ({ compression: 'zstd', compressedData: zstd.compress(data, 3) }),
  });
  await writer.start({ profile: '', library: 'halemu export mcap (@mcap/core)' });

  const channels = new Map();   // stream id -> { id, sequence }
  const schemas = new Map();    // schema name -> MCAP schema id
  let lineNo = 0;
  const lines = readline.createInterface({ input: process.stdin, crlfDelay: Infinity });
  try {
    for await (const line of lines) {
      ++lineNo;
      if (line.length === 0) continue;
      const rec = JSON.parse(line);
      if (rec.c !== undefined) {
        const ch = channels.get(rec.c);
        if (!ch) throw new Error(`message on undeclared channel ${rec.c}`);
        const t = BigInt(rec.t);
        await writer.addMessage({
          channelId: ch.id, sequence: ch.sequence++, logTime: t, publishTime: t,
          data: encoder.encode(JSON.stringify(rec.m)),
        });
      } else if (rec.channel) {
        const { id, topic, schema, schema_json: own } = rec.channel;
        if (!schemas.has(schema)) {
          let definition = own;
          if (schema.startsWith('foxglove.')) {
            definition = foxgloveSchemas[schema.slice('foxglove.'.length)];
            if (!definition) throw new Error(`@foxglove/schemas has no ${schema}`);
          }
          if (!definition) throw new Error(`channel ${topic}: schema ${schema} without its JSON schema`);
          schemas.set(schema, await writer.registerSchema({
            name: schema, encoding: 'jsonschema', data: encoder.encode(JSON.stringify(definition)),
          }));
        }
        const mcapId = await writer.registerChannel({
          topic, schemaId: schemas.get(schema), messageEncoding: 'json', metadata: new Map(),
        });
        channels.set(id, { id: mcapId, sequence: 0 });
      } else if (rec.metadata) {
        await writer.addMetadata({
          name: rec.metadata.name, metadata: new Map(Object.entries(rec.metadata.values)),
        });
      } else {
        throw new Error('neither a message, a channel nor metadata');
      }
    }
    await writer.end();
    await handle.close();
  } catch (e) {
    process.stderr.write(`mcap-writer: stdin line ${lineNo}: ${e.message}\n`);
    await handle.close();
    process.exit(1);
  }
}

main().catch((e) => {
  process.stderr.write(`mcap-writer: ${e.message}\n`);
  process.exit(1);
});
