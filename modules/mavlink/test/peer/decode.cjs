#!/usr/bin/env node
// Peer for modules/mavlink/test/peer_test.cpp: decodes a file of MAVLink packets with node-mavlink and
// prints one JSON line per packet: header fields and every field value by its XML name; then one line
// {"known_ids": [...]} with the ids node-mavlink has a CRC_EXTRA for (it drops frames of other ids).
// Usage: node decode.cjs FILE
const { createReadStream } = require('node:fs')
const { createMavLinkStream, minimal, common, ardupilotmega, MSG_ID_MAGIC_NUMBER } = require('node-mavlink')

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...ardupilotmega.REGISTRY }

function plain(v) {
  if (typeof v === 'bigint') return v.toString()
  if (Array.isArray(v)) return v.map(plain)
  if (typeof v === 'number' && !Number.isFinite(v)) return null
  return v
}

const parser = createMavLinkStream(createReadStream(process.argv[2]))
parser.on('data', packet => {
  const h = packet.header
  const out = { msgid: h.msgid, sysid: h.sysid, compid: h.compid, seq: h.seq, length: h.payloadLength }
  const clazz = REGISTRY[h.msgid]
  if (clazz) {
    const data = packet.protocol.data(packet.payload, clazz)
    out.fields = {}
    for (const f of clazz.FIELDS) out.fields[f.source] = plain(data[f.name])
  }
  process.stdout.write(JSON.stringify(out) + '\n')
})
parser.on('end', () => {
  process.stdout.write(JSON.stringify({ known_ids: Object.keys(MSG_ID_MAGIC_NUMBER).map(Number) }) + '\n')
})
