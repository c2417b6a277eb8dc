'use strict';
// Conformance of mantis_bag's MCAP files with independent implementations:
//  - bags written by mantis_bag (each chunk compression) are read with @mcap/core
//    (McapIndexedReader and McapStreamReader, CRC validation on, @mcap/support decompressors)
//    and every message is decoded with @foxglove/rosmsg2-serialization from the schema text
//    stored in the file;
//  - a file written by @mcap/core's McapWriter (ros2 profile, chunked, plain and zstd) is read
//    back by mantis_bag (dump helper and `mantis-bag info --verify --json`).
// Run by ctest with NODE_PATH, MANTIS_BAG_TOOL, MANTIS_BAG_CLI and MANTIS_BAG_TEST_DIR set.

const test = require('node:test');
const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const { execFileSync } = require('node:child_process');

function loadDeps() {
  try {
    return {
      core: require('@mcap/core'),
      support: require('@mcap/support'),
      rosmsg: require('@foxglove/rosmsg'),
      ser: require('@foxglove/rosmsg2-serialization'),
      zstd: require('@foxglove/wasm-zstd'),
    };
  } catch (e) {
    throw new Error(
      `npm packages not found (NODE_PATH=${process.env.NODE_PATH}); install them with ` +
      `'npm ci' in tests/js of the workspace: ${e.message}`);
  }
}

function requiredEnv(name) {
  const v = process.env[name];
  if (!v) {
    throw new Error(`environment variable ${name} is not set (run this test through ctest)`);
  }
  return v;
}

const deps = loadDeps();
const tool = requiredEnv('MANTIS_BAG_TOOL');
const cli = requiredEnv('MANTIS_BAG_CLI');
const outDir = requiredEnv('MANTIS_BAG_TEST_DIR');

function bufferReadable(buf) {
  return {
    size: async () => BigInt(buf.length),
    read: async (offset, size) => {
      const end = offset + size;
      if (end > BigInt(buf.length)) {
        throw new Error(`read past end: ${offset}+${size} > ${buf.length}`);
      }
      return new Uint8Array(buf.buffer, buf.byteOffset + Number(offset), Number(size));
    },
  };
}

function mcapFilesOf(dir) {
  return fs.readdirSync(dir).filter((f) => f.endsWith('.mcap')).map((f) => path.join(dir, f));
}

function checkFields(topic, decoded, fields, where) {
  if (topic === '/chatter') {
    assert.equal(decoded.data, fields.data, `${where}: data`);
    return;
  }
  assert.equal(decoded.stamp.sec, fields.stamp.sec, `${where}: stamp.sec`);
  assert.equal(decoded.stamp.nanosec, fields.stamp.nanosec, `${where}: stamp.nanosec`);
  assert.equal(decoded.id, fields.id, `${where}: id`);
  assert.equal(decoded.value, fields.value, `${where}: value`);
  assert.equal(decoded.label, fields.label, `${where}: label`);
  assert.deepEqual(Array.from(decoded.payload), fields.payload, `${where}: payload`);
  assert.equal(decoded.flag, fields.flag, `${where}: flag`);
}

let expected;
test.before(() => {
  fs.rmSync(outDir, { recursive: true, force: true });
  fs.mkdirSync(outDir, { recursive: true });
  execFileSync(tool, ['write', outDir], { stdio: ['ignore', 'inherit', 'inherit'] });
  expected = JSON.parse(fs.readFileSync(path.join(outDir, 'expected.json'), 'utf8'));
});

for (const compression of ['none', 'lz4', 'zstd']) {
  test(`McapIndexedReader reads and decodes the ${compression} bag`, async () => {
    const bag = expected.bags.find((b) => b.compression === compression);
    const decompressHandlers = await deps.support.loadDecompressHandlers();
    const files = mcapFilesOf(bag.dir);
    assert.equal(files.length, 1);
    const buf = fs.readFileSync(files[0]);
    const reader = await deps.core.McapIndexedReader.Initialize({
      readable: bufferReadable(buf), decompressHandlers,
    });
    assert.equal(reader.header.profile, 'ros2');
    assert.ok(reader.chunkIndexes.length > 3, 'several chunks');
    for (const ci of reader.chunkIndexes) {
      assert.equal(ci.compression, compression === 'none' ? '' : compression);
    }
    assert.equal(reader.statistics.messageCount, BigInt(bag.messages.length));
    const decoders = new Map();
    for (const [id, ch] of reader.channelsById) {
      assert.equal(ch.messageEncoding, 'cdr');
      const schema = reader.schemasById.get(ch.schemaId);
      assert.equal(schema.encoding, 'ros2msg');
      const qos = ch.metadata.get('offered_qos_profiles');
      assert.match(qos, /history: keep_last/);
      assert.match(qos, /deadline:\n\s+sec: 0\n\s+nsec: 0/);
      assert.ok(ch.metadata.has('topic_type_hash'));
      const text = new TextDecoder().decode(schema.data);
      decoders.set(id, new deps.ser.MessageReader(deps.rosmsg.parse(text, { ros2: true })));
    }
    let i = 0;
    for await (const msg of reader.readMessages({ validateCrcs: true })) {
      const want = bag.messages[i];
      const ch = reader.channelsById.get(msg.channelId);
      const where = `${compression} message ${i}`;
      assert.equal(ch.topic, want.topic, `${where}: topic`);
      assert.equal(msg.logTime, BigInt(want.log_time), `${where}: logTime`);
      assert.equal(msg.publishTime, BigInt(want.publish_time), `${where}: publishTime`);
      assert.equal(msg.sequence, 0, `${where}: sequence (rosbag2 writes 0)`);
      checkFields(want.topic, decoders.get(msg.channelId).readMessage(msg.data), want.fields, where);
      i++;
    }
    assert.equal(i, bag.messages.length);
    // The rosbag2 metadata record carries metadata.yaml.
    let found = false;
    for await (const m of reader.readMetadata({ name: 'rosbag2' })) {
      const yaml = m.metadata.get('serialized_metadata');
      assert.match(yaml, /rosbag2_bagfile_information:/);
      assert.match(yaml, /version: 9/);
      assert.match(yaml, /storage_identifier: mcap/);
      assert.match(yaml, new RegExp(`message_count: ${bag.messages.length}`));
      found = true;
    }
    assert.ok(found, 'rosbag2 metadata record present');
    const md = fs.readFileSync(path.join(bag.dir, 'metadata.yaml'), 'utf8');
    assert.match(md, /type_description_hash: RIHS01_df668c74/);
    assert.match(md, /durability: transient_local/);
  });

  test(`McapStreamReader validates every record of the ${compression} bag`, async () => {
    const bag = expected.bags.find((b) => b.compression === compression);
    const decompressHandlers = await deps.support.loadDecompressHandlers();
    const buf = fs.readFileSync(mcapFilesOf(bag.dir)[0]);
    const reader = new deps.core.McapStreamReader({ decompressHandlers, validateCrcs: true });
    // Feed in odd-sized pieces to exercise record boundaries.
    for (let off = 0; off < buf.length; off += 777) {
      reader.append(new Uint8Array(buf.subarray(off, Math.min(buf.length, off + 777))));
    }
    const counts = {};
    const schemas = new Map();
    const channels = new Map();
    let messages = 0;
    let record;
    while ((record = reader.nextRecord())) {
      counts[record.type] = (counts[record.type] || 0) + 1;
      if (record.type === 'Schema') { schemas.set(record.id, record); }
      if (record.type === 'Channel') { channels.set(record.id, record); }
      if (record.type === 'Message') {
        const ch = channels.get(record.channelId);
        const schema = schemas.get(ch.schemaId);
        const r = new deps.ser.MessageReader(
          deps.rosmsg.parse(new TextDecoder().decode(schema.data), { ros2: true }));
        const want = bag.messages.filter((m) => m.log_time === String(record.logTime));
        assert.equal(want.length, 1);
        checkFields(want[0].topic, r.readMessage(record.data), want[0].fields,
          `${compression} stream message ${messages}`);
        messages++;
      }
    }
    assert.ok(reader.done(), 'stream reader reached the footer');
    assert.equal(messages, bag.messages.length);
    for (const t of ['Header', 'Footer', 'DataEnd', 'Statistics', 'ChunkIndex', 'MessageIndex',
      'SummaryOffset', 'Metadata', 'MetadataIndex']) {
      assert.ok(counts[t] > 0, `record type ${t} present`);
    }
  });
}

async function writeJsMcap(file, compressChunk) {
  const parts = [];
  let pos = 0n;
  const writable = {
    write: async (b) => { parts.push(Buffer.from(b)); pos += BigInt(b.byteLength); },
    position: () => pos,
  };
  const w = new deps.core.McapWriter({ writable, useChunks: true, chunkSize: 512, compressChunk });
  await w.start({ profile: 'ros2', library: 'mcap-js conformance test' });
  const sampleText = 'int32 id\nstring label\nuint8[] payload\nfloat64 value\n';
  const stringText = 'string data\n';
  const sampleId = await w.registerSchema({
    name: 'js_msgs/msg/Sample', encoding: 'ros2msg', data: new TextEncoder().encode(sampleText),
  });
  const stringId = await w.registerSchema({
    name: 'std_msgs/msg/String', encoding: 'ros2msg', data: new TextEncoder().encode(stringText),
  });
  const qos = '- history: keep_last\n  depth: 5\n  reliability: best_effort\n  durability: volatile\n' +
    '  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n' +
    '  liveliness: automatic\n  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n' +
    '  avoid_ros_namespace_conventions: false\n';
  const ch1 = await w.registerChannel({
    topic: '/js/sample', schemaId: sampleId, messageEncoding: 'cdr',
    metadata: new Map([['offered_qos_profiles', qos], ['topic_type_hash', '']]),
  });
  const ch2 = await w.registerChannel({
    topic: '/js/chatter', schemaId: stringId, messageEncoding: 'cdr',
    metadata: new Map([['offered_qos_profiles', qos], ['topic_type_hash', '']]),
  });
  const sampleWriter = new deps.ser.MessageWriter(deps.rosmsg.parse(sampleText, { ros2: true }));
  const stringWriter = new deps.ser.MessageWriter(deps.rosmsg.parse(stringText, { ros2: true }));
  const written = [];
  for (let i = 0; i < 80; i++) {
    // Log times go back and forth so that chunks overlap and order has to be merged.
    const logTime = 5000000000n + BigInt((i % 2 === 0 ? i : 100 - i) * 1000);
    const isSample = i % 3 !== 0;
    const data = isSample
      ? sampleWriter.writeMessage({
        id: i, label: `js-${i}`, payload: new Uint8Array(i % 9).fill(i), value: i / 8,
      })
      : stringWriter.writeMessage({ data: `from js ${i}` });
    const msg = {
      channelId: isSample ? ch1 : ch2, sequence: i, logTime, publishTime: logTime - 7n, data,
    };
    await w.addMessage(msg);
    written.push(msg);
  }
  await w.end();
  fs.writeFileSync(file, Buffer.concat(parts));
  written.sort((a, b) => (a.logTime < b.logTime ? -1 : a.logTime > b.logTime ? 1 : 0));
  return written;
}

for (const variant of ['plain', 'zstd']) {
  test(`mantis_bag reads an MCAP written by @mcap/core McapWriter (${variant} chunks)`, async () => {
    await deps.zstd.isLoaded;
    const compressChunk = variant === 'zstd'
      ? (data) => ({ compression: 'zstd', compressedData: new Uint8Array(deps.zstd.compress(data)) })
      : undefined;
    const file = path.join(outDir, `from_js_${variant}.mcap`);
    const written = await writeJsMcap(file, compressChunk);
    const dumped = JSON.parse(execFileSync(tool, ['dump', file], { encoding: 'utf8' }));
    assert.equal(dumped.messages.length, written.length);
    dumped.messages.forEach((m, i) => {
      const w = written[i];
      assert.equal(m.log_time, String(w.logTime), `message ${i}: log_time`);
      assert.equal(m.publish_time, String(w.publishTime), `message ${i}: publish_time`);
      assert.equal(m.sequence, w.sequence, `message ${i}: sequence`);
      assert.equal(m.topic, w.channelId === 0 ? '/js/sample' : '/js/chatter', `message ${i}: topic`);
      assert.equal(m.data, Buffer.from(w.data).toString('hex'), `message ${i}: bytes`);
    });
    const info = JSON.parse(execFileSync(cli, ['info', file, '--verify', '--json'], { encoding: 'utf8' }));
    assert.equal(info.message_count, written.length);
    assert.equal(info.files[0].from_summary, true);
    const byName = Object.fromEntries(info.topics.map((t) => [t.name, t]));
    assert.equal(byName['/js/sample'].type, 'js_msgs/msg/Sample');
    assert.equal(byName['/js/sample'].message_count, written.filter((w) => w.channelId === 0).length);
    assert.equal(byName['/js/chatter'].type, 'std_msgs/msg/String');
    assert.equal(info.start_time_ns, Number(written[0].logTime));
    assert.deepEqual(info.warnings, []);
  });
}
