#!/usr/bin/env node
// The other side of topex's MAVLink cross-check: node-mavlink, an independent implementation.
//
//   node peer.js decode  < hex frames, one datagram per line  > one JSON object per line
//   node peer.js encode  < one JSON message per line          > one hex frame per line
//
// Field names are the XML's (snake_case). Values that JSON cannot carry travel as strings:
// 64-bit integers as decimal text, non-finite floats as "NaN", "Infinity", "-Infinity".
// An encode line is {"name": "HEARTBEAT" | "msgid": 0, "sysid", "compid", "seq", "fields": {...}};
// every field not given is sent as 0 (node-mavlink would otherwise serialize undefined enums).
'use strict';

const readline = require('readline');
const {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common,
} = require('node-mavlink');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const BY_NAME = {};
for (const clazz of Object.values(REGISTRY)) BY_NAME[clazz.MSG_NAME] = clazz;

const is64 = (type) => type.startsWith('uint64_t') || type.startsWith('int64_t');

function toJsonValue(value) {
  if (typeof value === 'bigint') return value.toString();
  if (typeof value === 'number' && !Number.isFinite(value)) return String(value);
  if (Array.isArray(value)) return value.map(toJsonValue);
  return value;
}

function fromJsonValue(value, field) {
  const base = field.type.replace('[]', '');
  const one = (v) => {
    if (is64(base)) return BigInt(v);
    if (typeof v === 'string' && base !== 'char') return Number(v);  // "NaN", "Infinity"
    return v;
  };
  if (field.type === 'char[]') return String(value);
  if (field.type.endsWith('[]')) return value.map(one);
  return one(value);
}

function zeroOf(field) {
  if (field.type === 'char[]') return '';
  if (field.type.endsWith('[]')) return new Array(field.length).fill(is64(field.type) ? 0n : 0);
  return is64(field.type) ? 0n : 0;
}

// The splitter is a stream that keeps partial frames between writes: one fresh splitter per
// datagram, ended after it, so nothing carries over from one line to the next.
function decodeDatagram(bytes) {
  return new Promise((resolve, reject) => {
    const splitter = new MavLinkPacketSplitter();
    const parser = new MavLinkPacketParser();
    const frames = [];
    parser.on('data', (packet) => {
      const clazz = REGISTRY[packet.header.msgid];
      const frame = {
        msgid: packet.header.msgid,
        name: clazz ? clazz.MSG_NAME : null,
        magic: packet.buffer[0],
        len: packet.header.payloadLength,
        incompat_flags: packet.header.incompatibilityFlags,
        seq: packet.header.seq,
        sysid: packet.header.sysid,
        compid: packet.header.compid,
        signed: packet.signature !== null,
      };
      if (clazz) {
        const data = packet.protocol.data(packet.payload, clazz);
        frame.fields = {};
        for (const field of clazz.FIELDS) {
          frame.fields[field.source] = toJsonValue(data[field.name]);
        }
      }
      frames.push(frame);
    });
    parser.on('end', () => resolve({
      frames,
      valid: splitter.validPackages,
      invalid: splitter.invalidPackages,
      unknown: splitter.unknownPackagesCount,
    }));
    parser.on('error', reject);
    splitter.on('error', reject);
    splitter.pipe(parser);
    splitter.end(bytes);
  });
}

function encodeMessage(spec) {
  const clazz = spec.name !== undefined ? BY_NAME[spec.name] : REGISTRY[spec.msgid];
  if (!clazz) throw new Error(`unknown message ${spec.name ?? spec.msgid}`);
  const msg = new clazz();
  const given = { ...(spec.fields || {}) };
  for (const field of clazz.FIELDS) {
    if (field.source in given) {
      msg[field.name] = fromJsonValue(given[field.source], field);
      delete given[field.source];
    } else {
      msg[field.name] = zeroOf(field);
    }
  }
  const left = Object.keys(given);
  if (left.length) throw new Error(`${clazz.MSG_NAME} has no field(s) ${left.join(', ')}`);
  const protocol = new MavLinkProtocolV2(spec.sysid ?? 1, spec.compid ?? 1);
  return protocol.serialize(msg, spec.seq ?? 0).toString('hex');
}

async function main() {
  const mode = process.argv[2];
  if (mode !== 'decode' && mode !== 'encode') {
    process.stderr.write('usage: node peer.js decode|encode < lines\n');
    process.exit(2);
  }
  const lines = readline.createInterface({ input: process.stdin, crlfDelay: Infinity });
  for await (const raw of lines) {
    const line = raw.trim();
    if (line === '') continue;
    try {
      if (mode === 'decode') {
        if (!/^([0-9a-fA-F]{2})*$/.test(line)) throw new Error('not hex');
        const result = await decodeDatagram(Buffer.from(line, 'hex'));
        process.stdout.write(JSON.stringify(result) + '\n');
      } else {
        process.stdout.write(encodeMessage(JSON.parse(line)) + '\n');
      }
    } catch (err) {
      // One answer per line keeps the caller's lines and ours in step.
      process.stdout.write(JSON.stringify({ error: String(err.message || err) }) + '\n');
    }
  }
}

main().catch((err) => {
  process.stderr.write(`peer: ${err.stack || err}\n`);
  process.exit(1);
});
