#!/usr/bin/env node
// Peer for modules/ardrone/test/peer_test.cpp: feeds a file of PaVE video stream to ar-drone 0.3.3's
// PaVEParser in CHUNK-byte pieces (default 1000) and prints one JSON line per frame it emits (header
// fields and payload length), then {"end": true, "error": ...} (its parser stops at a bad signature).
// Usage: node pave.cjs FILE [CHUNK]
const fs = require('node:fs')
const PaVEParser = require('ar-drone/lib/video/PaVEParser')

const bytes = fs.readFileSync(process.argv[2])
const chunk = Number(process.argv[3] || 1000)
const parser = new PaVEParser()
let error = null
parser.on('error', e => { error = String(e.message) })
parser.on('data', f => {
  const o = {}
  for (const [k, v] of Object.entries(f)) {
    if (k === 'payload') o.payload_length = v.length
    else if (!Buffer.isBuffer(v)) o[k] = v
  }
  process.stdout.write(JSON.stringify(o) + '\n')
})
for (let i = 0; i < bytes.length && error === null; i += chunk) parser.write(bytes.subarray(i, i + chunk))
process.stdout.write(JSON.stringify({ end: true, error }) + '\n')
