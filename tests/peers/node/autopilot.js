#!/usr/bin/env node
// A small autopilot on node-mavlink and dgram that plays the vehicle for flyloc's MAVLink offboard
// vehicle in the cross tests (docs/mavlink.md, "The test autopilot"). Loopback only; it exits after
// --lifetime seconds whatever happens.
//
//   node autopilot.js (--connect PORT | --listen PORT) --log FILE [--flavour px4|ardupilot]
//        [--heartbeat-hz 2] [--telemetry-hz 20] [--stop-heartbeat-after S] [--lifetime 20]
//        [--disarm-after-landing 1] [--no-extended-sys-state]
//
// --connect sends to 127.0.0.1:PORT (flyloc listening, as with PX4 SITL); --listen binds
// 127.0.0.1:PORT (0: any free port) and answers whoever sent last. It prints one JSON line,
// {"ready": true, "port": N}, once bound. It sends HEARTBEAT (armed flag, custom mode) at
// --heartbeat-hz until --stop-heartbeat-after, answers every COMMAND_LONG with a COMMAND_ACK
// (arm, takeoff, land, set mode, set message interval; OFFBOARD only if a setpoint arrived in the
// last 0.5 s, as PX4 does), integrates velocity setpoints to positions through a 0.2 s first-order
// lag, and streams LOCAL_POSITION_NED, GLOBAL_POSITION_INT, ATTITUDE_QUATERNION (--telemetry-hz,
// or what SET_MESSAGE_INTERVAL asks), HOME_POSITION (1 Hz) and EXTENDED_SYS_STATE (1 Hz; its
// landed_state as PX4's land detector says it; none with --no-extended-sys-state). Landing, it
// touches down (event "landed", landed_state ON_GROUND) and disarms --disarm-after-landing s
// later (event "disarmed"), as PX4 does after COM_DISARM_LAND. Every message it receives is one
// JSON line in the log: {"t": s since start, "name", "sysid", "compid", "seq", "fields": {...}}
// (MAVLink field names; NaN becomes null), and its own events are lines with "event".
'use strict';
const dgram = require('dgram');
const fs = require('fs');
const { minimal, common, MavLinkProtocolV2, MavLinkPacketSplitter, MavLinkPacketParser } =
  require('node-mavlink');

// --- arguments ------------------------------------------------------------------------------------
function parseArgs(argv) {
  const o = { flavour: 'px4', heartbeatHz: 2, telemetryHz: 20, stopHeartbeatAfter: Infinity,
              lifetime: 20, sysid: 1, compid: 1, disarmAfterLanding: 1, extendedSysState: true };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i], v = argv[i + 1];
    const num = () => { i++; const n = Number(v); if (!Number.isFinite(n)) usage(`${a} needs a number`); return n; };
    if (a === '--connect') o.connect = num();
    else if (a === '--listen') o.listen = num();
    else if (a === '--log') { o.log = v; i++; }
    else if (a === '--flavour') { o.flavour = v; i++; }
    else if (a === '--heartbeat-hz') o.heartbeatHz = num();
    else if (a === '--telemetry-hz') o.telemetryHz = num();
    else if (a === '--stop-heartbeat-after') o.stopHeartbeatAfter = num();
    else if (a === '--lifetime') o.lifetime = num();
    else if (a === '--disarm-after-landing') o.disarmAfterLanding = num();
    else if (a === '--no-extended-sys-state') o.extendedSysState = false;
    else usage(`unknown argument ${a}`);
  }
  if ((o.connect === undefined) === (o.listen === undefined)) usage('one of --connect, --listen');
  if (!o.log) usage('--log FILE');
  if (o.flavour !== 'px4' && o.flavour !== 'ardupilot') usage('--flavour px4|ardupilot');
  if (!(o.lifetime > 0 && o.lifetime <= 120)) usage('--lifetime from 0 to 120 s');
  if (!(o.heartbeatHz > 0 && o.telemetryHz > 0)) usage('rates must be > 0');
  return o;
}
function usage(why) {
  process.stderr.write(`autopilot.js: ${why}\n`);
  process.exit(2);
}
const opt = parseArgs(process.argv.slice(2));

// --- clock and log --------------------------------------------------------------------------------
const t0 = process.hrtime.bigint();
const now = () => Number(process.hrtime.bigint() - t0) * 1e-9;
const logFd = fs.openSync(opt.log, 'w');
function log(obj) {
  fs.writeSync(logFd, JSON.stringify({ t: Number(now().toFixed(6)), ...obj }) + '\n');
}

// --- MAVLink --------------------------------------------------------------------------------------
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const protocol = new MavLinkProtocolV2(opt.sysid, opt.compid);
let seq = 0;
const toJson = (v) => (typeof v === 'bigint' ? v.toString() : Array.isArray(v) ? v.map(toJson) : v);
// A message's fields under their MAVLink (snake_case) names.
function fieldsOf(data, clazz) {
  const out = {};
  for (const f of clazz.FIELDS) out[f.source] = toJson(data[f.name]);
  return out;
}
// A message of `clazz` from MAVLink field names.
function make(clazz, fields) {
  const msg = new clazz();
  for (const f of clazz.FIELDS) if (f.source in fields) msg[f.name] = fields[f.source];
  return msg;
}

const socket = dgram.createSocket('udp4');
let peer = opt.connect !== undefined ? { address: '127.0.0.1', port: opt.connect } : null;
function send(clazz, fields) {
  if (!peer) return;
  const frame = protocol.serialize(make(clazz, fields), seq);
  seq = (seq + 1) & 0xff;
  socket.send(frame, peer.port, peer.address);
}

// --- the vehicle ----------------------------------------------------------------------------------
const PX4 = opt.flavour === 'px4';
// custom_mode as HEARTBEAT reports it: PX4 main << 16 | sub << 24; ArduPilot copter numbers.
const MODE = PX4
  ? { velocity: 6 << 16, hold: (4 << 16) | (3 << 24), land: (4 << 16) | (6 << 24),
      takeoff: (4 << 16) | (2 << 24), initial: 3 << 16 /* POSCTL */ }
  : { velocity: 4, hold: 5, land: 9, takeoff: 4, initial: 0 /* STABILIZE */ };
const RESULT = { ACCEPTED: 0, TEMPORARILY_REJECTED: 1, DENIED: 2, UNSUPPORTED: 3 };
const HOME = { lat: 47.3977419, lon: 8.5455938, alt: 488.0, north: 1.0, east: 2.0 };

const v = {
  armed: false, mode: MODE.initial, takingOff: false, takeoffHeight: 0,
  n: HOME.north, e: HOME.east, d: 0, vn: 0, ve: 0, vd: 0, yaw: 0,
  setpoint: null, setpointT: -Infinity, touchdownT: null,
};
const intervals = { 0: 1 / opt.heartbeatHz, 31: 1 / opt.telemetryHz, 32: 1 / opt.telemetryHz,
                    33: 1 / opt.telemetryHz, 242: 1.0 };
if (opt.extendedSysState) intervals[245] = 1.0;
const due = {};
for (const id of Object.keys(intervals)) due[id] = 0;
let heartbeatStopped = false, lastHeartbeatT = null;

function setMode(mode) {
  if (mode !== v.mode) log({ event: 'mode', custom_mode: mode });
  v.mode = mode;
}

function execute(cmd, t) {
  switch (cmd.command) {
    case 400:  // MAV_CMD_COMPONENT_ARM_DISARM
      v.armed = cmd.param1 > 0.5;
      if (v.armed) v.touchdownT = null;
      return RESULT.ACCEPTED;
    case 22:  // MAV_CMD_NAV_TAKEOFF: PX4 param7 AMSL, ArduPilot above home and GUIDED only
      if (!v.armed) return RESULT.DENIED;
      if (!PX4 && v.mode !== MODE.velocity) return RESULT.DENIED;
      v.takeoffHeight = PX4 ? cmd.param7 - HOME.alt : cmd.param7;
      v.takingOff = true;
      if (PX4) setMode(MODE.takeoff);
      return RESULT.ACCEPTED;
    case 21:  // MAV_CMD_NAV_LAND
      v.takingOff = false;
      setMode(MODE.land);
      return RESULT.ACCEPTED;
    case 176: {  // MAV_CMD_DO_SET_MODE
      const mode = PX4 ? ((cmd.param2 << 16) | (cmd.param3 << 24)) >>> 0 : cmd.param2;
      if (PX4 && mode === MODE.velocity && !(t - v.setpointT < 0.5)) {
        return RESULT.TEMPORARILY_REJECTED;  // PX4: OFFBOARD needs setpoints streaming
      }
      v.takingOff = false;
      setMode(mode);
      return RESULT.ACCEPTED;
    }
    case 511: {  // MAV_CMD_SET_MESSAGE_INTERVAL (param2 us; -1 off; 0 default)
      const id = cmd.param1;
      if (!(id in intervals)) return RESULT.UNSUPPORTED;
      intervals[id] = cmd.param2 > 0 ? cmd.param2 * 1e-6 : cmd.param2 < 0 ? Infinity : intervals[id];
      return RESULT.ACCEPTED;
    }
    default:
      return RESULT.UNSUPPORTED;
  }
}

function onMessage(name, clazz, packet, fields, t) {
  if (name === 'SET_POSITION_TARGET_LOCAL_NED') {
    v.setpoint = fields;
    v.setpointT = t;
  } else if (name === 'COMMAND_LONG') {
    const result = execute(fields, t);
    send(common.CommandAck, { command: fields.command, result, progress: 0, result_param2: 0,
                              target_system: packet.header.sysid,
                              target_component: packet.header.compid });
    log({ event: 'ack', command: fields.command, result });
  }
}

// Velocity the mode asks for, then a 0.2 s first-order lag; the ground is at down = 0.
function step(dt, t) {
  let tn = 0, te = 0, td = 0;
  const isMode = (m) => v.mode === m;
  if (v.takingOff) {
    td = -2;
    if (-v.d >= v.takeoffHeight) {
      v.takingOff = false;
      if (PX4) setMode(MODE.hold);
    }
  } else if (isMode(MODE.velocity) && v.setpoint && t - v.setpointT < 0.5) {
    tn = v.setpoint.vx; te = v.setpoint.vy; td = v.setpoint.vz;
    if ((v.setpoint.type_mask & 1024) === 0) v.yaw = v.setpoint.yaw;
  } else if (isMode(MODE.land)) {
    td = 2;
  }
  if (!v.armed) tn = te = td = 0;
  const a = Math.min(1, dt / 0.2);
  v.vn += (tn - v.vn) * a; v.ve += (te - v.ve) * a; v.vd += (td - v.vd) * a;
  v.n += v.vn * dt; v.e += v.ve * dt; v.d += v.vd * dt;
  if (v.d > 0) {
    v.d = 0; v.vd = 0;
    if (isMode(MODE.land) && v.armed && v.touchdownT === null) { v.touchdownT = t; log({ event: 'landed' }); }
  }
  if (v.touchdownT !== null && v.armed && t - v.touchdownT >= opt.disarmAfterLanding) {
    v.armed = false;
    log({ event: 'disarmed' });
  }
}

function sendStream(id, t) {
  const ms = Math.floor(t * 1e3) >>> 0;
  const R = 6378137.0, deg = 180 / Math.PI;
  if (id === 0) {
    send(minimal.Heartbeat, { type: 2, autopilot: PX4 ? 12 : 3,
                              base_mode: 1 | (v.armed ? 128 : 0), custom_mode: v.mode >>> 0,
                              system_status: v.armed ? 4 : 3, mavlink_version: 3 });
    lastHeartbeatT = t;
  } else if (id === 32) {
    send(common.LocalPositionNed, { time_boot_ms: ms, x: v.n, y: v.e, z: v.d,
                                    vx: v.vn, vy: v.ve, vz: v.vd });
  } else if (id === 33) {
    const lat = HOME.lat + (v.n - HOME.north) / R * deg;
    const lon = HOME.lon + (v.e - HOME.east) / (R * Math.cos(HOME.lat / deg)) * deg;
    send(common.GlobalPositionInt, {
      time_boot_ms: ms, lat: Math.round(lat * 1e7), lon: Math.round(lon * 1e7),
      alt: Math.round((HOME.alt - v.d) * 1e3), relative_alt: Math.round(-v.d * 1e3),
      vx: Math.round(v.vn * 100), vy: Math.round(v.ve * 100), vz: Math.round(v.vd * 100),
      hdg: Math.round((((v.yaw * deg) % 360) + 360) % 360 * 100) % 36000 });
  } else if (id === 31) {
    send(common.AttitudeQuaternion, { time_boot_ms: ms, q1: Math.cos(v.yaw / 2), q2: 0, q3: 0,
                                      q4: Math.sin(v.yaw / 2), rollspeed: 0, pitchspeed: 0,
                                      yawspeed: 0, repr_offset_q: [0, 0, 0, 0] });
  } else if (id === 245) {
    // MAV_LANDED_STATE: 1 ON_GROUND, 2 IN_AIR, 3 TAKEOFF, 4 LANDING.
    const landed = v.d >= 0 && !v.takingOff ? 1 : v.takingOff ? 3 : v.mode === MODE.land ? 4 : 2;
    send(common.ExtendedSysState, { vtol_state: 0, landed_state: landed });
  } else if (id === 242) {
    send(common.HomePosition, { latitude: Math.round(HOME.lat * 1e7),
                                longitude: Math.round(HOME.lon * 1e7),
                                altitude: Math.round(HOME.alt * 1e3), x: HOME.north, y: HOME.east,
                                z: 0, q: [1, 0, 0, 0], approach_x: 0, approach_y: 0,
                                approach_z: 0, time_usec: BigInt(Math.round(t * 1e6)) });
  }
}

// --- wiring ---------------------------------------------------------------------------------------
const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => log({ event: 'crc_error' }) });
const parser = new MavLinkPacketParser();
splitter.pipe(parser);
parser.on('data', (packet) => {
  const t = now();
  const clazz = REGISTRY[packet.header.msgid];
  if (!clazz) {
    log({ name: null, msgid: packet.header.msgid, sysid: packet.header.sysid,
          compid: packet.header.compid });
    return;
  }
  const fields = fieldsOf(packet.protocol.data(packet.payload, clazz), clazz);
  log({ name: clazz.MSG_NAME, sysid: packet.header.sysid, compid: packet.header.compid,
        seq: packet.header.seq, fields });
  onMessage(clazz.MSG_NAME, clazz, packet, fields, t);
});

socket.on('message', (msg, rinfo) => {
  if (opt.listen !== undefined) peer = { address: rinfo.address, port: rinfo.port };
  splitter.write(msg);
});
socket.on('error', (err) => {
  log({ event: 'socket_error', message: String(err) });
  finish(1);
});

let lastT = 0;
function tick() {
  const t = now();
  step(t - lastT, t);
  lastT = t;
  if (!heartbeatStopped && t >= opt.stopHeartbeatAfter) {
    heartbeatStopped = true;
    log({ event: 'heartbeat_stopped', last_heartbeat_t: lastHeartbeatT });
  }
  for (const id of Object.keys(intervals)) {
    if (id === '0' && heartbeatStopped) continue;
    if (t >= due[id] && Number.isFinite(intervals[id])) {
      sendStream(Number(id), t);
      due[id] = Math.max(due[id] + intervals[id], t);  // a steady average, no burst after a stall
    }
  }
}

let finished = false;
function finish(code) {
  if (finished) return;
  finished = true;
  log({ event: 'exit', code });
  fs.closeSync(logFd);
  socket.close();
  process.exit(code);
}

const bind = opt.listen !== undefined ? opt.listen : 0;
socket.bind(bind, '127.0.0.1', () => {
  log({ event: 'start', flavour: opt.flavour, port: socket.address().port,
        connect: opt.connect ?? null });
  process.stdout.write(JSON.stringify({ ready: true, port: socket.address().port }) + '\n');
  setInterval(tick, 5);
  setTimeout(() => finish(0), opt.lifetime * 1000);  // the hard lifetime
});
process.on('SIGTERM', () => finish(0));
