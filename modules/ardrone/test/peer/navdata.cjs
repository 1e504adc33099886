#!/usr/bin/env node
// Peer for modules/ardrone/test/peer_test.cpp: parses one navdata datagram (a file) with ar-drone
// 0.3.3's parser and prints what it read as one JSON object: header, every drone-state flag by its mask,
// sequence number, vision flag, navdata_demo's fields (raw units restored: the parser divides by 1000),
// and the names of the options it found. Usage: node navdata.cjs FILE
const fs = require('node:fs')
const parseNavdata = require('ar-drone/lib/navdata/parseNavdata')

const nd = parseNavdata(fs.readFileSync(process.argv[2]))
const out = { header: nd.header, sequence: nd.sequenceNumber, vision_flag: nd.visionFlag, state_bits: {} }
for (const [name, mask] of Object.entries(parseNavdata.DRONE_STATES)) {
  out.state_bits[Math.log2(mask >>> 0)] = { name, value: nd.droneState[name] }
}
const codeOf = (table, name) => Number(Object.keys(table).find(k => table[k] === name))
if (nd.demo) {
  const d = nd.demo
  out.demo = {
    fly_state: codeOf(parseNavdata.FLY_STATES, d.flyState),
    control_state: codeOf(parseNavdata.CONTROL_STATES, d.controlState),
    battery_percent: d.batteryPercentage,
    theta_deg: d.frontBackDegrees,
    phi_deg: d.leftRightDegrees,
    psi_deg: d.clockwiseDegrees,
    altitude_m: d.altitude,
    vx_mm_s: d.velocity.x,
    vy_mm_s: d.velocity.y,
    vz_mm_s: d.velocity.z,
    frame_index: d.frameIndex,
    drone_camera_translation_z: d.drone.camera.translation.z,
  }
}
const optionIds = Object.fromEntries(Object.entries(parseNavdata.OPTION_IDS).map(([k, v]) => [v, Number(k)]))
out.option_tags = Object.keys(nd).filter(k => k in optionIds).map(k => optionIds[k])
if (nd.time !== undefined) out.time_ms = nd.time
process.stdout.write(JSON.stringify(out) + '\n')
