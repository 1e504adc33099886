#!/usr/bin/env node
// Peer for modules/ardrone/test/peer_test.cpp: builds AT commands with ar-drone 0.3.3's client and
// prints the exact text it would send. Reads a JSON array from stdin; each element is
//   {"seq": N, "method": "ref"|"pcmd"|"ftrim"|"config"|"ctrl", "args": [...]}   one command serialized, or
//   {"batch": [ {method, args}, ... ]}   the datagram its UdpControl sends for these queued commands
// (sequence numbers from 0, as its client counts). Prints a JSON array of strings.
const AtCommandCreator = require('ar-drone/lib/control/AtCommandCreator')
const UdpControl = require('ar-drone/lib/control/UdpControl')

const input = JSON.parse(require('node:fs').readFileSync(0, 'utf8'))
const creator = new AtCommandCreator()
const out = input.map(item => {
  if (item.batch) {
    const sent = []
    const socket = { send: (buf, off, len) => sent.push(buf.subarray(off, off + len).toString('latin1')), close: () => {} }
    const control = new UdpControl({ socket })
    for (const c of item.batch) control[c.method](...(c.args || []))
    control.flush()
    return sent.join('|DATAGRAM|')
  }
  return creator[item.method](...(item.args || [])).serialize(item.seq)
})
process.stdout.write(JSON.stringify(out) + '\n')
