#!/usr/bin/env node
// node-mavlink as the other side of flyloc's MAVLink codec (docs/mavlink.md, "Cross tests").
//   node mavlink_peer.js encode < messages.json   one hex frame per line
//   node mavlink_peer.js decode < frames.hex      one JSON object per decoded frame, then a summary
// messages.json: [{"name": "HEARTBEAT", "version": 2, "seq": 0, "sysid": 1, "compid": 1,
//                  "signed": {"link_id": 0, "timestamp_ms": 1e12}, "fields": {...}}]
// Field names are MAVLink's (snake_case); uint64/int64 values are decimal strings (JSON numbers
// lose their low bits); arrays are JSON arrays.
'use strict';
const {
  minimal, common, ardupilotmega, MavLinkProtocolV1, MavLinkProtocolV2, MavLinkPacketSplitter,
  MavLinkPacketParser, MavLinkPacketSignature,
} = require('node-mavlink');

// ardupilotmega for MOUNT_STATUS, which flyloc reads from ArduPilot tlogs.
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...ardupilotmega.REGISTRY };
const BY_NAME = Object.fromEntries(Object.values(REGISTRY).map((c) => [c.MSG_NAME, c]));
const is64 = (type) => /^u?int64_t/.test(type);

function readStdin() {
  return require('fs').readFileSync(0, 'utf8');
}

function encode() {
  const out = [];
  for (const m of JSON.parse(readStdin())) {
    const clazz = BY_NAME[m.name];
    if (!clazz) throw new Error(`unknown message ${m.name}`);
    const msg = new clazz();
    for (const f of clazz.FIELDS) {
      if (!(f.source in (m.fields || {}))) continue;
      const v = m.fields[f.source];
      msg[f.name] = is64(f.type) ? BigInt(v) : v;
    }
    const sysid = m.sysid ?? 1, compid = m.compid ?? 1, seq = m.seq ?? 0;
    let frame;
    if (m.version === 1) {
      frame = new MavLinkProtocolV1(sysid, compid).serialize(msg, seq);
    } else if (m.signed) {
      // The signed flag is part of the checksummed header, so the protocol must carry it.
      const protocol = new MavLinkProtocolV2(sysid, compid, MavLinkProtocolV2.IFLAG_SIGNED);
      const key = MavLinkPacketSignature.key('flyloc cross test');
      frame = protocol.sign(protocol.serialize(msg, seq), m.signed.link_id, key,
                            m.signed.timestamp_ms);
    } else {
      frame = new MavLinkProtocolV2(sysid, compid).serialize(msg, seq);
    }
    out.push(frame.toString('hex'));
  }
  process.stdout.write(out.join('\n') + '\n');
}

function toJson(value) {
  if (typeof value === 'bigint') return value.toString();
  if (Array.isArray(value)) return value.map(toJson);
  return value;
}

function decode() {
  const bytes = Buffer.from(readStdin().replace(/\s+/g, ''), 'hex');
  let crcErrors = 0;
  const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { crcErrors++; } });
  const parser = new MavLinkPacketParser();
  const lines = [];
  splitter.pipe(parser);
  parser.on('data', (packet) => {
    const clazz = REGISTRY[packet.header.msgid];
    const fields = {};
    if (clazz) {
      const data = packet.protocol.data(packet.payload, clazz);
      for (const f of clazz.FIELDS) fields[f.source] = toJson(data[f.name]);
    }
    lines.push(JSON.stringify({
      name: clazz ? clazz.MSG_NAME : null,
      msgid: packet.header.msgid,
      version: packet.protocol instanceof MavLinkProtocolV1 ? 1 : 2,
      seq: packet.header.seq,
      sysid: packet.header.sysid,
      compid: packet.header.compid,
      payload_length: packet.header.payloadLength,
      signed: packet.signature !== null,
      fields,
    }));
  });
  parser.on('end', () => {
    lines.push(JSON.stringify({ summary: true, crc_errors: crcErrors,
                                unknown: splitter.unknownPackagesCount }));
    process.stdout.write(lines.join('\n') + '\n');
  });
  splitter.end(bytes);
}

const mode = process.argv[2];
if (mode === 'encode') encode();
else if (mode === 'decode') decode();
else {
  process.stderr.write('usage: mavlink_peer.js encode|decode\n');
  process.exit(2);
}
