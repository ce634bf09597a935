// The other direction of the peer check: node-mavlink (an independent implementation generated
// from the XML) encodes every message deckhand reads, with values across each field's range, a
// truncated copy (trailing zeros cut) and a signed copy of each; the expected decoding goes to a
// text file, one line per field element: "packet offset type value name", floats as their
// float32 bit pattern, integers exact. test_telemetry_node_read decodes the packets with
// deckhand's parser and compares every line.
// Usage: node encode_packets.mjs PACKETS.bin EXPECTED.txt
import { writeFileSync } from 'node:fs';

let mavlink;
try {
  mavlink = await import('node-mavlink');
} catch (e) {
  console.error(`node-mavlink missing: run "npm ci" in ${new URL('.', import.meta.url).pathname} (${e.message})`);
  process.exit(2);
}
const { MavLinkProtocolV2, minimal, common, ardupilotmega } = mavlink;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...ardupilotmega.REGISTRY };

// Every message deckhand's companion link reads (src/companion/autopilot_link.h).
const READ = [0, 1, 26, 30, 31, 32, 33, 77, 105, 108, 111, 116, 129, 132, 193, 245, 253];

// A deterministic generator (xorshift32), so every run writes the same bytes.
let state = 0x9e3779b9;
const rnd = () => {
  state ^= state << 13; state >>>= 0;
  state ^= state >>> 17;
  state ^= state << 5; state >>>= 0;
  return state / 4294967296;
};
const f32 = new Float32Array(1);
const u32 = new Uint32Array(f32.buffer);
const floatBits = (v) => { f32[0] = v; return u32[0]; };

const RANGES = {
  uint8_t: [0, 255], int8_t: [-128, 127], uint16_t: [0, 65535], int16_t: [-32768, 32767],
  uint32_t: [0, 4294967295], int32_t: [-2147483648, 2147483647], char: [32, 126],
  uint8_t_mavlink_version: [0, 255],
};
const value = (type) => {
  if (type === 'float') {
    const pick = rnd();
    if (pick < 0.1) return 0;
    if (pick < 0.2) return -1e-7 * rnd();
    return (rnd() - 0.5) * 10 ** Math.floor(rnd() * 8 - 3);
  }
  if (type === 'double') return (rnd() - 0.5) * 1e3;
  if (type === 'uint64_t') return BigInt(Math.floor(rnd() * 2 ** 32)) * 65536n + BigInt(Math.floor(rnd() * 65536));
  if (type === 'int64_t') return (BigInt(Math.floor(rnd() * 2 ** 32)) * 65536n) * (rnd() < 0.5 ? -1n : 1n);
  const [lo, hi] = RANGES[type];
  const pick = rnd();
  if (pick < 0.1) return lo;
  if (pick < 0.2) return hi;
  return lo + Math.floor(rnd() * (hi - lo + 1));
};
const sizeOf = { float: 4, double: 8, uint64_t: 8, int64_t: 8, uint32_t: 4, int32_t: 4,
  uint16_t: 2, int16_t: 2, uint8_t: 1, int8_t: 1, char: 1, uint8_t_mavlink_version: 1 };

const packets = [];
const lines = [];
const key = Buffer.alloc(32, 7);
let seq = 0;
const emit = (clazz, msg, what, signed) => {
  const proto = new MavLinkProtocolV2(1, 1, signed ? MavLinkProtocolV2.IFLAG_SIGNED : 0);
  let buf = proto.serialize(msg, seq++ & 0xff);
  if (signed) buf = proto.sign(buf, 3, key, 1_700_000_000_000);
  const index = packets.length;
  packets.push(buf);
  lines.push(`# ${index} ${clazz.MSG_NAME} ${what} msgid=${clazz.MSG_ID} wire=${buf[1]}${signed ? ' signed' : ''}`);
  for (const field of clazz.FIELDS) {
    const base = field.type.replace('[]', '');
    const n = field.type.endsWith('[]') ? field.length : 1;
    const v = msg[field.name];
    for (let i = 0; i < n; i += 1) {
      let e = n === 1 ? v : v[i];
      if (base === 'char') e = i < v.length ? v.charCodeAt(i) : 0;
      const text = base === 'float' ? `f${floatBits(e)}` : (typeof e === 'bigint' ? e.toString() : String(e));
      lines.push(`${index} ${field.offset + i * sizeOf[base]} ${base} ${text} ${field.source}${n > 1 ? `[${i}]` : ''}`);
    }
  }
};

for (const id of READ) {
  const clazz = REGISTRY[id];
  if (!clazz) { console.error(`node-mavlink has no message ${id}`); process.exit(1); }
  const full = new clazz();
  const first = new clazz();
  for (const [k, field] of clazz.FIELDS.entries()) {
    const base = field.type.replace('[]', '');
    const n = field.type.endsWith('[]') ? field.length : 1;
    let v;
    if (base === 'char') {
      v = Array.from({ length: n - Math.floor(rnd() * 10) }, () => String.fromCharCode(value('char'))).join('');
    } else {
      v = n === 1 ? value(base) : Array.from({ length: n }, () => value(base));
    }
    full[field.name] = v;
    const zero = base === 'char' ? '' : (n === 1 ? (typeof v === 'bigint' ? 0n : 0) : Array(n).fill(0));
    first[field.name] = k === 0 ? v : zero;
  }
  emit(clazz, full, 'full', false);
  emit(clazz, first, 'first-field-only', false);
  emit(clazz, full, 'full', true);
}

const [binPath, txtPath] = process.argv.slice(2);
writeFileSync(binPath, Buffer.concat(packets));
writeFileSync(txtPath, `${lines.join('\n')}\n`);
console.log(`node-mavlink: encoded ${packets.length} packets of ${READ.length} messages into ${binPath}`);
