// Conformance of Mantis' C++ CDR codec with independent ROS 2 tooling:
// @foxglove/rosmsg parses our ros2msg schema text, @foxglove/rosmsg2-serialization decodes
// the bytes our C++ wrote (every field compared with what C++ says it wrote) and writes the
// same values back; the bytes must be identical and our C++ must decode them to the same values.
'use strict';
const { test } = require('node:test');
const assert = require('node:assert');
const fs = require('node:fs');
const path = require('node:path');
const { execFileSync } = require('node:child_process');

const tool = process.env.MANTIS_CONFORMANCE_TOOL;
const dir = process.env.MANTIS_CONFORMANCE_DIR || fs.mkdtempSync('/tmp/mantis-cdr-');

let rosmsg, serialization;
try {
  rosmsg = require('@foxglove/rosmsg');
  serialization = require('@foxglove/rosmsg2-serialization');
} catch (e) {
  throw new Error('npm packages missing (run ./launch_scripts/setup.sh, which installs them ' +
    'into tests/js/node_modules): ' + e.message);
}

// JSON with 64-bit integers kept as strings (JSON.parse would round them).
function parseJsonExact(text) {
  return JSON.parse(text.replace(/([:\[,])(-?\d{16,})(?=[,\]}])/g, '$1"$2"'));
}

function compare(expected, actual, where) {
  if (typeof actual === 'bigint') {
    assert.strictEqual(String(actual), String(expected), where);
    return;
  }
  if (ArrayBuffer.isView(actual)) {
    assert.ok(Array.isArray(expected), `${where}: expected an array`);
    assert.strictEqual(actual.length, expected.length, `${where}: length`);
    for (let i = 0; i < actual.length; i++) {
      compare(expected[i], actual[i], `${where}[${i}]`);
    }
    return;
  }
  if (Array.isArray(actual)) {
    assert.ok(Array.isArray(expected), `${where}: expected an array`);
    assert.strictEqual(actual.length, expected.length, `${where}: length`);
    actual.forEach((v, i) => compare(expected[i], v, `${where}[${i}]`));
    return;
  }
  if (actual !== null && typeof actual === 'object') {
    const keys = Object.keys(expected);
    assert.deepStrictEqual(Object.keys(actual).sort(), keys.slice().sort(), `${where}: fields`);
    for (const k of keys) compare(expected[k], actual[k], `${where}.${k}`);
    return;
  }
  if (typeof actual === 'number' && typeof expected === 'number') {
    if (actual === expected || Math.fround(expected) === actual) return;
    assert.fail(`${where}: ${actual} != ${expected}`);
  }
  if (typeof actual === 'boolean' && typeof expected === 'number') {
    assert.strictEqual(actual, expected !== 0, where);
    return;
  }
  assert.strictEqual(actual, expected, where);
}

test('C++ serialised samples decode identically with @foxglove/rosmsg2-serialization', () => {
  assert.ok(tool, 'MANTIS_CONFORMANCE_TOOL not set');
  fs.mkdirSync(dir, { recursive: true });
  execFileSync(tool, ['write', dir, '20261212']);
  const index = JSON.parse(fs.readFileSync(path.join(dir, 'index.json'), 'utf8'));
  const types = new Set();
  for (const item of index) {
    types.add(item.type);
    const schema = fs.readFileSync(path.join(dir, item.schema), 'utf8');
    const defs = rosmsg.parse(schema, { ros2: true });
    const reader = new serialization.MessageReader(defs);
    const writer = new serialization.MessageWriter(defs);
    const bytes = fs.readFileSync(path.join(dir, item.base + '.cdr'));
    const expected = parseJsonExact(fs.readFileSync(path.join(dir, item.base + '.json'), 'utf8'));
    const decoded = reader.readMessage(bytes);
    compare(expected, decoded, item.base);

    const rewritten = Buffer.from(writer.writeMessage(decoded));
    assert.deepStrictEqual(rewritten, bytes, `${item.base}: JS writer bytes differ from C++`);
    fs.writeFileSync(path.join(dir, item.base + '.js.cdr'), rewritten);
  }
  for (const t of ['sensor_msgs/msg/Image', 'sensor_msgs/msg/PointCloud2',
    'sensor_msgs/msg/CameraInfo', 'tf2_msgs/msg/TFMessage', 'vision_msgs/msg/Detection2DArray',
    'nav_msgs/msg/OccupancyGrid', 'rmw_dds_common/msg/ParticipantEntitiesInfo',
    'composition_interfaces/srv/LoadNode_Request', 'composition_interfaces/srv/LoadNode_Response']) {
    assert.ok(types.has(t), `conformance set lacks ${t}`);
  }
});

test('bytes written by the JS writer decode in C++ to the same values', () => {
  execFileSync(tool, ['read', dir]);
  const index = JSON.parse(fs.readFileSync(path.join(dir, 'index.json'), 'utf8'));
  for (const item of index) {
    const expected = fs.readFileSync(path.join(dir, item.base + '.json'), 'utf8');
    const actual = fs.readFileSync(path.join(dir, item.base + '.cpp.json'), 'utf8');
    assert.strictEqual(actual, expected, item.base);
  }
});

test('a JS-built message with edge values decodes in C++', () => {
  const schema = fs.readFileSync(path.join(dir, 'sensor_msgs.msg.Image.schema'), 'utf8');
  const defs = rosmsg.parse(schema, { ros2: true });
  const writer = new serialization.MessageWriter(defs);
  const msg = {
    header: { stamp: { sec: -2147483648, nanosec: 4294967295 }, frame_id: 'camera_optical_frame' },
    height: 2, width: 3, encoding: 'rgb8', is_bigendian: 0, step: 9,
    data: new Uint8Array([0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 255]),
  };
  fs.writeFileSync(path.join(dir, 'sensor_msgs.msg.Image.0.js.cdr'), writer.writeMessage(msg));
  execFileSync(tool, ['read', dir]);
  const back = JSON.parse(fs.readFileSync(path.join(dir, 'sensor_msgs.msg.Image.0.cpp.json'), 'utf8'));
  assert.strictEqual(back.header.stamp.sec, -2147483648);
  assert.strictEqual(back.header.stamp.nanosec, 4294967295);
  assert.strictEqual(back.header.frame_id, 'camera_optical_frame');
  assert.strictEqual(back.step, 9);
  assert.deepStrictEqual(back.data, Array.from(msg.data));
});
