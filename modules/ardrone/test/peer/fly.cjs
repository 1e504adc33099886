#!/usr/bin/env node
// Peer for modules/ardrone/link/test/client_peer_test.cpp: ar-drone 0.3.3's client flies a drone at
// HOST (AT commands to AT_PORT, navdata from NAVDATA_PORT): take off, forward at 0.3 for 0.6 s, stop,
// land. Prints one JSON line per client event and a last line {"done": true, ...}; exits 1 after
// 15 s without finishing, so a test never hangs. Usage: node fly.cjs HOST AT_PORT NAVDATA_PORT
const arDrone = require('ar-drone')

const [host, atPort, navPort] = [process.argv[2], Number(process.argv[3]), Number(process.argv[4])]
const client = new arDrone.Client({
  udpControl: new arDrone.UdpControl({ ip: host, port: atPort }),
  udpNavdataStream: new arDrone.UdpNavdataStream({ ip: host, port: navPort }),
})
const events = []
let navdata = 0
let maxAltitude = 0
const log = e => { events.push(e); process.stdout.write(JSON.stringify({ event: e }) + '\n') }
for (const e of ['takeoff', 'hovering', 'flying', 'landing', 'landed']) client.on(e, () => log(e))
client.on('navdata', nd => {
  navdata++
  if (nd.demo) maxAltitude = Math.max(maxAltitude, nd.demo.altitudeMeters)
})
const giveUp = setTimeout(() => { process.stdout.write(JSON.stringify({ done: false, events }) + '\n'); process.exit(1) }, 15000)
client.resume()
client.takeoff(() => {
  client.front(0.3)
  setTimeout(() => {
    client.stop()
    client.land(() => {
      clearTimeout(giveUp)
      // A few more resends so the drone sees the landed client's hover commands, then out.
      setTimeout(() => {
        process.stdout.write(JSON.stringify({ done: true, events, navdata, max_altitude_m: maxAltitude }) + '\n')
        process.exit(0)
      }, 200)
    })
  }, 600)
})
