#!/usr/bin/env node
// A stand-in autopilot for topexd's end-to-end test, decoding with node-mavlink, an
// implementation independent of topex's codec.
//
//   node autopilot.js [--seconds N] [--pose] [--key KEYHEX [--link-id L] [--hostile]]
//
// Binds 127.0.0.1 on a port the system picks and prints {"port": P} as its first line. Then it
// decodes every datagram it receives; after the first one it answers the sender twice a second
// with a HEARTBEAT (sysid 1, compid 1, PX4 quadrotor). It ends when it receives the STATUSTEXT
// "topex: daemon stopping" or after N seconds (default 20), printing one JSON summary line:
//   {"counts": {NAME: n}, "times_ms": {NAME: [t...]}, "setpoints": [{fields}...],
//    "heartbeat": {fields of the first}, "statustext": [text...], "sources": ["sys/comp"],
//    "invalid": n, "unknown": n, "ended_by": "status" | "timeout"}
// --pose adds a LOCAL_POSITION_NED at (1, 2, -3) ten times a second.
// --key plays a signing autopilot (node-mavlink's MAVLink 2 signing, 32-byte key as 64 hex
// digits): every frame it sends is signed on link L (default 1) with a timestamp that rises by at
// least one tick per frame, and every frame it receives is checked against the key. The summary
// then has "signing": {"frames", "matched", "mismatched", "unsigned", "link_ids": [...],
// "rising": true if each link's timestamps only went up, "first_ts", "last_ts", "end_ts"}.
// --hostile, with --key, sends with each HEARTBEAT what the daemon must refuse: an unsigned
// HEARTBEAT and LOCAL_POSITION_NED at (100, 100, -100), the same two signed with another key at
// (50, 50, -50), and the last signed LOCAL_POSITION_NED again, byte for byte (a replay); the
// summary counts them in "sent".
'use strict';

const dgram = require('dgram');
const {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, MavLinkPacketSignature,
  minimal, common,
} = require('node-mavlink');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

const args = process.argv.slice(2);
const secondsAt = args.indexOf('--seconds');
const seconds = secondsAt >= 0 ? Number(args[secondsAt + 1]) : 20;
const option = (name) => { const i = args.indexOf(name); return i >= 0 ? args[i + 1] : undefined; };
const sendPose = args.includes('--pose');
const keyHex = option('--key');
if (keyHex !== undefined && !/^[0-9a-fA-F]{64}$/.test(keyHex)) {
  process.stderr.write('autopilot: --key takes 64 hex digits\n');
  process.exit(2);
}
const key = keyHex !== undefined ? Buffer.from(keyHex, 'hex') : null;
// Another key, for the frames the daemon must refuse: every byte of ours flipped.
const wrongKey = key ? Buffer.from(key.map((b) => b ^ 0xff)) : null;
const linkId = Number(option('--link-id') || 1);
const hostile = key !== null && args.includes('--hostile');

const summary = {
  counts: {}, times_ms: {}, setpoints: [], heartbeat: null, statustext: [], sources: [],
  invalid: 0, unknown: 0, ended_by: 'timeout',
};
if (key) {
  summary.signing = {
    frames: 0, matched: 0, mismatched: 0, unsigned: 0, link_ids: [], rising: true,
    first_ts: null, last_ts: null, end_ts: null,
  };
  summary.sent = { signed: 0, unsigned: 0, wrong_key: 0, replays: 0 };
}
const lastTsByLink = {};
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
const signedProtocol = new MavLinkProtocolV2(1, 1, MavLinkProtocolV2.IFLAG_SIGNED);
let seq = 0;
let lastSentTs = 0;
let lastSignedPose = null;
let poseTimer = null;

// The spec's clock, 10 µs ticks since 2015-01-01, never the same twice on this link: node's
// sign() takes milliseconds, so two frames within one would otherwise share a stamp.
function nextTimestamp() {
  lastSentTs = Math.max((Date.now() - MavLinkProtocolV2.SIGNATURE_START_TIME) * 100, lastSentTs + 1);
  return lastSentTs;
}

function signedFrame(message, withKey) {
  const signed = signedProtocol.sign(signedProtocol.serialize(message, seq++ & 255), linkId, withKey);
  const signature = new MavLinkPacketSignature(signed);
  signature.timestamp = nextTimestamp();
  signature.signature = signature.calculate(withKey);
  return signed;
}

function send(message) {
  const bytes = key ? signedFrame(message, key) : protocol.serialize(message, seq++ & 255);
  if (key) summary.sent.signed += 1;
  socket.send(bytes, sender.port, sender.address);
  return bytes;
}

function heartbeat() {
  const hb = new minimal.Heartbeat();
  hb.customMode = 393216;
  hb.type = minimal.MavType.QUADROTOR;
  hb.autopilot = minimal.MavAutopilot.PX4;
  hb.baseMode = 129;
  hb.systemStatus = minimal.MavState.ACTIVE;
  hb.mavlinkVersion = 3;
  return hb;
}

function position(x, y, z) {
  const p = new common.LocalPositionNed();
  p.timeBootMs = Date.now() - begin;
  p.x = x;
  p.y = y;
  p.z = z;
  p.vx = 0;
  p.vy = 0;
  p.vz = 0;
  return p;
}

function sendHeartbeat() {
  if (!sender) return;
  send(heartbeat());
  if (!hostile) return;
  for (const message of [heartbeat(), position(100, 100, -100)]) {
    socket.send(protocol.serialize(message, seq++ & 255), sender.port, sender.address);
    summary.sent.unsigned += 1;
  }
  for (const message of [heartbeat(), position(50, 50, -50)]) {
    socket.send(signedFrame(message, wrongKey), sender.port, sender.address);
    summary.sent.wrong_key += 1;
  }
  if (lastSignedPose) {
    socket.send(lastSignedPose, sender.port, sender.address);
    summary.sent.replays += 1;
  }
}

function sendPosition() {
  if (!sender) return;
  lastSignedPose = send(position(1, 2, -3));
}

// What the daemon signed: our key, one link id, stamps that only rise.
function checkSignature(packet) {
  const s = summary.signing;
  s.frames += 1;
  if (packet.signature === null) {
    s.unsigned += 1;
    return;
  }
  if (packet.signature.matches(key)) s.matched += 1; else s.mismatched += 1;
  const link = packet.signature.linkId;
  const ts = packet.signature.timestamp;
  if (!s.link_ids.includes(link)) s.link_ids.push(link);
  if (lastTsByLink[link] !== undefined && ts <= lastTsByLink[link]) s.rising = false;
  lastTsByLink[link] = ts;
  if (s.first_ts === null) s.first_ts = ts;
  s.last_ts = ts;
}

function finish(reason) {
  if (finished) return;
  finished = true;
  summary.ended_by = reason;
  clearInterval(replyTimer);
  clearInterval(poseTimer);
  if (key) summary.signing.end_ts = (Date.now() - MavLinkProtocolV2.SIGNATURE_START_TIME) * 100;
  clearTimeout(limitTimer);  // nothing may keep the event loop alive after the summary
  process.stdout.write(JSON.stringify(summary) + '\n');
  socket.close();
}

socket.on('message', async (bytes, rinfo) => {
  if (!sender) {
    sender = { address: rinfo.address, port: rinfo.port };
    sendHeartbeat();
    replyTimer = setInterval(sendHeartbeat, 500);
    if (sendPose) {
      sendPosition();
      poseTimer = setInterval(sendPosition, 100);
    }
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
    if (key) checkSignature(packet);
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
