#!/usr/bin/env node
// Peer for modules/mavlink/test/peer_test.cpp: the message ids, names and CRC_EXTRA ("magic number")
// of every message in mavlink-mappings (the version this folder's package.json pins), with its fields in
// wire order (name, type, array length, extension), as one JSON object.
const mappings = require('mavlink-mappings')
const out = {}
for (const dialect of ['minimal', 'common', 'ardupilotmega', 'uavionix', 'icarous']) {
  const registry = mappings[dialect] && mappings[dialect].REGISTRY
  if (!registry) continue
  for (const [id, clazz] of Object.entries(registry)) out[id] = {
    name: clazz.MSG_NAME, crc_extra: clazz.MAGIC_NUMBER, dialect,
    fields: clazz.FIELDS.map(f => [f.name, f.type, f.length, f.extension]),
  }
}
process.stdout.write(JSON.stringify(out) + '\n')
