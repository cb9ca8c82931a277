// The wire formats of gridnav.viewer.wire: a map as packed bits, a plan as one binary message; and the
// orientations of the nav_msgs/Path the page saves (gridnav.io.paths' heading rule).

export function b64ToBytes(text) {
  const raw = atob(text);
  const out = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
  return out;
}

export function bytesToB64(bytes) {
  let raw = "";
  const step = 0x8000;
  for (let i = 0; i < bytes.length; i += step) {
    raw += String.fromCharCode.apply(null, bytes.subarray(i, i + step));
  }
  return btoa(raw);
}

// A boolean grid sent as base64 of numpy.packbits (row-major, most significant bit first).
export function decodeMask(text, n) {
  const packed = b64ToBytes(text);
  const mask = new Uint8Array(n);
  for (let i = 0; i < n; i++) mask[i] = (packed[i >> 3] >> (7 - (i & 7))) & 1;
  return mask;
}

// {shape, blocked (packbits, base64), cost (float32, base64) | null, ...} -> a map the page edits.
export function decodeMap(record) {
  const [rows, cols] = record.shape;
  const n = rows * cols;
  const blocked = decodeMask(record.blocked, n);
  let cost = null;
  if (record.cost) {
    const bytes = b64ToBytes(record.cost);
    cost = new Float32Array(bytes.buffer, bytes.byteOffset, n).slice();
  }
  const unknown = record.unknown ? decodeMask(record.unknown, n) : null;
  return {
    rows, cols, blocked, cost, unknown,
    resolution: record.resolution ?? null, origin: record.origin ?? null, name: record.name ?? null,
    start: record.start ?? null, goal: record.goal ?? null, preset: record.preset ?? {},
    robotRadius: record.robot_radius_m ?? null,
  };
}

export function encodeMap(map) {
  const n = map.rows * map.cols;
  const packed = new Uint8Array((n + 7) >> 3);
  for (let i = 0; i < n; i++) if (map.blocked[i]) packed[i >> 3] |= 0x80 >> (i & 7);
  let cost = null;
  if (map.cost) cost = bytesToB64(new Uint8Array(map.cost.buffer, map.cost.byteOffset, n * 4));
  return { shape: [map.rows, map.cols], blocked: bytesToB64(packed), cost,
           resolution: map.resolution, origin: map.origin };
}

const ARRAYS = { u1: Uint8Array, i4: Int32Array, f4: Float32Array, f8: Float64Array };

// "GNP1" | uint32 header length | JSON header | columns (8-byte aligned) -> {header, columns}.
export function decodePlan(buffer) {
  const bytes = new Uint8Array(buffer);
  const magic = String.fromCharCode(bytes[0], bytes[1], bytes[2], bytes[3]);
  if (magic !== "GNP1") throw new Error("not a gridnav plan message");
  const length = new DataView(buffer).getUint32(4, true);
  const header = JSON.parse(new TextDecoder().decode(bytes.subarray(8, 8 + length)));
  const base = 8 + length;
  const columns = {};
  for (const c of header.columns) {
    columns[c.name] = new ARRAYS[c.dtype](buffer, base + c.offset, c.count);
  }
  return { header, columns };
}

// The orientation [x, y, z, w] of each pose of a nav_msgs/Path through `points` ([x, y] metres), by the heading rule of
// gridnav.io.paths: each waypoint faces the next one that differs from it, the ones after the last move keep the
// heading before them, a path that never moves has the identity. The same operations as its _facing (square roots
// and divisions, no trigonometry), so the page saves the library's bits.
export function pathOrientations(points) {
  const out = [];
  let facing = [0, 0, 0, 1];
  let ahead = 0;
  for (let i = 0; i < points.length; i++) {
    const [x, y] = points[i];
    ahead = Math.max(ahead, i + 1);
    while (ahead < points.length && points[ahead][0] === x && points[ahead][1] === y) ahead++;
    if (ahead < points.length) facing = facingOf(points[ahead][0] - x, points[ahead][1] - y);
    out.push(facing);
  }
  return out;
}

function facingOf(dx, dy) {
  let length = Math.sqrt(dx * dx + dy * dy);
  if (length === 0 || length === Infinity) {  // the squares under- or overflowed: scale the direction first
    const m = Math.max(Math.abs(dx), Math.abs(dy));
    dx /= m;
    dy /= m;
    length = Math.sqrt(dx * dx + dy * dy);
  }
  const c = dx / length;
  const s = dy / length;
  if (c >= 0) {
    const w = Math.sqrt((1 + c) / 2);
    return [0, 0, s / (2 * w), w];
  }
  let z = Math.sqrt((1 - c) / 2);
  if (s < 0) z = -z;
  return [0, 0, z, s / (2 * z)];
}
