#!/usr/bin/env node
// node-mavlink's decode and encode rates on its own 3412-packet capture (modules/mavlink/bench/
// mavlink_bench.cpp measures ours on the same packets). Prints one JSON object.
//   decode: MavLinkPacketSplitter + MavLinkPacketParser, then protocol.data() of every packet
//   encode: protocol.serialize() of every decoded message
const { readFileSync } = require('node:fs')
const { PassThrough } = require('node:stream')
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common, ardupilotmega } = require('node-mavlink')

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...ardupilotmega.REGISTRY }
const bytes = readFileSync(process.argv[2])

function decodeOnce() {
  return new Promise(resolve => {
    const input = new PassThrough()
    const reader = input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser())
    const out = []
    reader.on('data', packet => {
      const clazz = REGISTRY[packet.header.msgid]
      if (clazz) out.push(packet.protocol.data(packet.payload, clazz))
    })
    reader.on('end', () => resolve(out))
    input.end(bytes)
  })
}

async function main() {
  let messages = await decodeOnce()
  let n = 0
  let t0 = process.hrtime.bigint()
  while (process.hrtime.bigint() - t0 < 3000000000n) {
    messages = await decodeOnce()
    n += messages.length
  }
  const decodeS = Number(process.hrtime.bigint() - t0) / 1e9
  const protocol = new MavLinkProtocolV2(1, 1)
  let m = 0
  t0 = process.hrtime.bigint()
  while (process.hrtime.bigint() - t0 < 3000000000n) {
    for (const msg of messages) protocol.serialize(msg, m++ & 255)
  }
  const encodeS = Number(process.hrtime.bigint() - t0) / 1e9
  process.stdout.write(JSON.stringify({ packets_per_pass: messages.length, decode_msgs_per_s: n / decodeS, encode_msgs_per_s: m / encodeS }) + '\n')
}
main()
