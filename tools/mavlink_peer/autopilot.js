#!/usr/bin/env node
// A stand-in autopilot for topexd's end-to-end test, decoding with node-mavlink, an
// implementation independent of topex's codec.
//
//   node autopilot.js [--seconds N]
//
// Binds 127.0.0.1 on a port the system picks and prints {"port": P} as its first line. Then it
// decodes every datagram it receives; after the first one it answers the sender twice a second
// with a HEARTBEAT (sysid 1, compid 1, PX4 quadrotor). It ends when it receives the STATUSTEXT
// "topex: daemon stopping" or after N seconds (default 20), printing one JSON summary line:
//   {"counts": {NAME: n}, "times_ms": {NAME: [t...]}, "setpoints": [{fields}...],
//    "heartbeat": {fields of the first}, "statustext": [text...], "sources": ["sys/comp"],
//    "invalid": n, "unknown": n, "ended_by": "status" | "timeout"}
'use strict';

const dgram = require('dgram');
const {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common,
} = require('node-mavlink');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

const args = process.argv.slice(2);
const secondsAt = args.indexOf('--seconds');
const seconds = secondsAt >= 0 ? Number(args[secondsAt + 1]) : 20;

const summary = {
  counts: {}, times_ms: {}, setpoints: [], heartbeat: null, statustext: [], sources: [],
  invalid: 0, unknown: 0, ended_by: 'timeout',
};
const begin = Date.now();
let sender = null;
let replyTimer = null;
let limitTimer = null;
let finished = false;

function plain(data, clazz) {
  const out = {};
  for (const field of clazz.FIELDS) {
    const v = data[field.name];
    out[field.source] = typeof v === 'bigint' ? v.toString() : v;
  }
  return out;
}

// The splitter is a stream that keeps partial frames: a fresh one per datagram.
function decode(bytes) {
  return new Promise((resolve, reject) => {
    const splitter = new MavLinkPacketSplitter();
    const parser = new MavLinkPacketParser();
    const packets = [];
    parser.on('data', (p) => packets.push(p));
    parser.on('end', () => {
      summary.invalid += splitter.invalidPackages;
      summary.unknown += splitter.unknownPackagesCount;
      resolve(packets);
    });
    parser.on('error', reject);
    splitter.on('error', reject);
    splitter.pipe(parser);
    splitter.end(bytes);
  });
}

const socket = dgram.createSocket('udp4');
const protocol = new MavLinkProtocolV2(1, 1);
let seq = 0;

function sendHeartbeat() {
  if (!sender) return;
  const hb = new minimal.Heartbeat();
  hb.customMode = 393216;
  hb.type = minimal.MavType.QUADROTOR;
  hb.autopilot = minimal.MavAutopilot.PX4;
  hb.baseMode = 129;
  hb.systemStatus = minimal.MavState.ACTIVE;
  hb.mavlinkVersion = 3;
  socket.send(protocol.serialize(hb, seq++ & 255), sender.port, sender.address);
}

function finish(reason) {
  if (finished) return;
  finished = true;
  summary.ended_by = reason;
  clearInterval(replyTimer);
  clearTimeout(limitTimer);  // nothing may keep the event loop alive after the summary
  process.stdout.write(JSON.stringify(summary) + '\n');
  socket.close();
}

socket.on('message', async (bytes, rinfo) => {
  if (!sender) {
    sender = { address: rinfo.address, port: rinfo.port };
    sendHeartbeat();
    replyTimer = setInterval(sendHeartbeat, 500);
  }
  const t = Date.now() - begin;
  let stopping = false;
  for (const packet of await decode(bytes)) {
    const clazz = REGISTRY[packet.header.msgid];
    const name = clazz ? clazz.MSG_NAME : String(packet.header.msgid);
    summary.counts[name] = (summary.counts[name] || 0) + 1;
    (summary.times_ms[name] = summary.times_ms[name] || []).push(t);
    const source = `${packet.header.sysid}/${packet.header.compid}`;
    if (!summary.sources.includes(source)) summary.sources.push(source);
    if (!clazz) continue;
    const fields = plain(packet.protocol.data(packet.payload, clazz), clazz);
    if (name === 'SET_POSITION_TARGET_LOCAL_NED') summary.setpoints.push(fields);
    if (name === 'HEARTBEAT' && summary.heartbeat === null) summary.heartbeat = fields;
    if (name === 'STATUSTEXT') {
      const text = String(fields.text).replace(/\0+$/, '');
      summary.statustext.push(text);
      if (text === 'topex: daemon stopping') stopping = true;
    }
  }
  // The daemon's last frames follow its stopping line within the same poll: give them a moment.
  if (stopping) setTimeout(() => finish('status'), 200);
});

socket.bind(0, '127.0.0.1', () => {
  process.stdout.write(JSON.stringify({ port: socket.address().port }) + '\n');
  limitTimer = setTimeout(() => finish('timeout'), seconds * 1000);
});
