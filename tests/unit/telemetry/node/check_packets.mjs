// Decodes deckhand's MAVLink packets with node-mavlink (an independent implementation) and
// checks every header field, every payload field and every CRC against what the C++ test
// says it encoded. Usage: node check_packets.mjs PACKETS.bin EXPECTED.json
import { readFileSync } from 'node:fs';
import { Readable } from 'node:stream';

let mavlink;
try {
  mavlink = await import('node-mavlink');
} catch (e) {
  console.error(`node-mavlink missing: run "npm ci" in ${new URL('.', import.meta.url).pathname} (${e.message})`);
  process.exit(2);
}
const { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } = mavlink;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

const [binPath, jsonPath] = process.argv.slice(2);
const bytes = readFileSync(binPath);
const expected = JSON.parse(readFileSync(jsonPath, 'utf8'));

let crcErrors = 0;
const packets = await new Promise((resolve, reject) => {
  const out = [];
  Readable.from([bytes])
    .pipe(new MavLinkPacketSplitter({}, { onCrcError: () => { crcErrors += 1; } }))
    .pipe(new MavLinkPacketParser())
    .on('data', (p) => out.push(p))
    .on('end', () => resolve(out))
    .on('error', reject);
});

let failures = 0;
let checks = 0;
const fail = (msg) => { failures += 1; console.error(`FAIL ${msg}`); };
const eq = (what, got, want) => {
  checks += 1;
  const same = typeof want === 'number' && typeof got === 'number'
    ? Object.is(got, want) || got === want
    : JSON.stringify(got) === JSON.stringify(want);
  if (!same) fail(`${what}: got ${JSON.stringify(got)}, want ${JSON.stringify(want)}`);
};

eq('CRC errors', crcErrors, 0);
eq('packet count', packets.length, expected.length);
for (let i = 0; i < Math.min(packets.length, expected.length); i += 1) {
  const p = packets[i];
  const e = expected[i];
  const tag = `packet ${i} (${e.name})`;
  eq(`${tag} magic`, p.header.magic, 0xfd);
  eq(`${tag} msgid`, p.header.msgid, e.msgid);
  eq(`${tag} seq`, p.header.seq, e.seq);
  eq(`${tag} sysid`, p.header.sysid, e.sysid);
  eq(`${tag} compid`, p.header.compid, e.compid);
  eq(`${tag} payload length (truncated)`, p.header.payloadLength, e.wire_length);
  eq(`${tag} crc`, p.crc, e.crc);
  const clazz = REGISTRY[p.header.msgid];
  if (!clazz) { fail(`${tag}: node-mavlink has no class for ${p.header.msgid}`); continue; }
  eq(`${tag} CRC_EXTRA agrees with node-mavlink`, clazz.MAGIC_NUMBER, e.crc_extra);
  eq(`${tag} full payload length agrees`, clazz.PAYLOAD_LENGTH, e.full_length);
  const data = p.protocol.data(p.payload, clazz);
  for (const [field, want] of Object.entries(e.fields)) {
    let got = data[field];
    if (typeof got === 'bigint') got = Number(got);
    if (Array.isArray(want)) {
      eq(`${tag} ${field}`, Array.from(got, (v) => Math.fround(v)), want.map((v) => Math.fround(v)));
    } else if (typeof want === 'number' && e.float_fields.includes(field)) {
      eq(`${tag} ${field}`, Math.fround(got), Math.fround(want));
    } else {
      eq(`${tag} ${field}`, got, want);
    }
  }
}
console.log(`node-mavlink: ${packets.length} packets, ${checks} checks, ${failures} failures`);
process.exit(failures === 0 ? 0 : 1);
