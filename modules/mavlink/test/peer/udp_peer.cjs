#!/usr/bin/env node
// Peer for modules/mavlink/test/peer_test.cpp, over UDP on 127.0.0.1 with node-mavlink:
//   node udp_peer.cjs THEIR_PORT PASSPHRASE SPEC.json
// Binds 127.0.0.1 on an ephemeral port and prints {"port": N}. Sends THEIR_PORT every message of SPEC
// (a JSON list of {name, signed, sysid, compid, fields: {xml_name: value}}), serialised and, where
// signed, signed by node-mavlink. Prints one JSON line per packet it receives, decoded by node-mavlink
// ({name, sysid, compid, signed, signature_ok, fields}), then {"done": true}. Exits after
// SPEC's count of received packets or 10 s, whichever comes first.
const dgram = require('node:dgram')
const { readFileSync } = require('node:fs')
const { PassThrough } = require('node:stream')
const {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, MavLinkPacketSignature,
  minimal, common, ardupilotmega,
} = require('node-mavlink')

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY, ...ardupilotmega.REGISTRY }
const BY_NAME = {}
for (const clazz of Object.values(REGISTRY)) BY_NAME[clazz.MSG_NAME] = clazz

const [theirPort, passphrase, specPath] = process.argv.slice(2)
const key = MavLinkPacketSignature.key(passphrase)
const spec = JSON.parse(readFileSync(specPath, 'utf8'))

function plain(v) {
  if (typeof v === 'bigint') return v.toString()
  if (Array.isArray(v)) return v.map(plain)
  if (typeof v === 'number' && !Number.isFinite(v)) return null
  return v
}

const sock = dgram.createSocket('udp4')
const input = new PassThrough()
const reader = input.pipe(new MavLinkPacketSplitter()).pipe(new MavLinkPacketParser())
let received = 0
const finish = () => {
  process.stdout.write(JSON.stringify({ done: true }) + '\n')
  sock.close()
  process.exit(0)
}
const timer = setTimeout(finish, 10000)
reader.on('data', packet => {
  const clazz = REGISTRY[packet.header.msgid]
  const out = { name: clazz ? clazz.MSG_NAME : null, sysid: packet.header.sysid, compid: packet.header.compid,
    signed: !!packet.signature, signature_ok: packet.signature ? packet.signature.matches(key) : null }
  if (clazz) {
    const data = packet.protocol.data(packet.payload, clazz)
    out.fields = {}
    for (const f of clazz.FIELDS) out.fields[f.source] = plain(data[f.name])
  }
  process.stdout.write(JSON.stringify(out) + '\n')
  if (++received >= spec.length) {
    clearTimeout(timer)
    finish()
  }
})
sock.on('message', buf => input.write(buf))
sock.bind(0, '127.0.0.1', () => {
  process.stdout.write(JSON.stringify({ port: sock.address().port }) + '\n')
  let seq = 0
  for (const m of spec) {
    const clazz = BY_NAME[m.name]
    const msg = new clazz()
    for (const f of clazz.FIELDS) {
      if (!(f.source in m.fields)) continue
      const v = m.fields[f.source]
      const wide = f.type.startsWith('uint64_t') || f.type.startsWith('int64_t')
      msg[f.name] = wide ? (Array.isArray(v) ? v.map(BigInt) : BigInt(v)) : v
    }
    const protocol = new MavLinkProtocolV2(m.sysid, m.compid, m.signed ? MavLinkProtocolV2.IFLAG_SIGNED : 0)
    let buf = protocol.serialize(msg, seq++ & 255)
    if (m.signed) buf = protocol.sign(buf, 3, key)
    sock.send(buf, Number(theirPort), '127.0.0.1')
  }
})
