#!/usr/bin/env bash
# The class soak: a class server (formica serve --class) and a class of
# simulated students (formica class-load) on loopback, twice. Run 1: a third
# of the way through, two hostile clients strike (1 000 random frames; one
# 10 MB frame); it fails unless no desync is left unresolved, p99 latency
# (input sent → step confirmed) is under 100 ms overall and in the 3 s after
# the hostile clients struck, and both were closed. Run 2: the server is
# killed and started again on its rooms' folder halfway; it fails unless
# every student comes back on the room's one trajectory. The reports are
# written as JSON.
#   FORMICA=target/release/formica CLIENTS=40 SECS=30 OUT=report.json scripts/class-soak.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
formica=${FORMICA:-$root/target/release/formica}
clients=${CLIENTS:-40}
secs=${SECS:-30}
out=${OUT:-$root/target/class-soak.json}
work=$(mktemp -d /tmp/formica-class.XXXXXX)
server=
cleanup() { [[ -n $server ]] && kill "$server" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT

# Starts the server on $1 (0: a free port); sets $server and $port.
start() {
  "$formica" serve "$root/web" --class --rooms "$work/rooms" --address "127.0.0.1:$1" > "$work/server.out" 2>&1 &
  server=$!
  for _ in $(seq 100); do
    port=$(sed -n 's|.*http://127\.0\.0\.1:\([0-9]*\)/ .*|\1|p' "$work/server.out" | head -1)
    [[ -n $port ]] && return 0
    sleep 0.1
  done
  echo "class-soak: FAILED: the server did not start" >&2; cat "$work/server.out" >&2; exit 1
}

# Run 1: the class and the hostile clients, for the latency and the drops.
start 0
"$formica" class-load --server "http://127.0.0.1:$port" --scenario "$root/worlds/test6.toml" \
  --clients "$clients" --seconds "$secs" --hostile --json "$out" > /dev/null
cat "$out"
node -e '
const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
const clients = Number(process.argv[2]);
const fail = [];
if (r.unresolved !== 0) fail.push(`${r.unresolved} students left on another trajectory`);
if (!(r.p99_latency_ms < 100)) fail.push(`p99 latency ${r.p99_latency_ms} ms, not under 100`);
if (!(r.p99_latency_after_hostile_ms < 100)) fail.push(`p99 latency after the hostile clients ${r.p99_latency_after_hostile_ms} ms`);
if (r.hostile_dropped !== 2) fail.push(`${r.hostile_dropped} of 2 hostile clients closed`);
if (!(r.latencies > clients * 10)) fail.push(`only ${r.latencies} inputs timed`);
if (fail.length) { console.error("class-soak: FAILED: " + fail.join("; ")); process.exit(1); }
console.log(`class-soak: ${clients} students, ${r.messages} messages, p50 ${r.p50_latency_ms.toFixed(1)} ms, p99 ${r.p99_latency_ms.toFixed(1)} ms (${r.p99_latency_after_hostile_ms.toFixed(1)} after the hostile clients), ${r.desyncs} desyncs (${r.unresolved} unresolved), ${r.reconnects} reconnects`);
' "$out" "$clients"

# Run 2: the server killed and started again halfway; every student must
# come back on the room's one trajectory.
restart="${out%.json}-restart.json"
"$formica" class-load --server "http://127.0.0.1:$port" --scenario "$root/worlds/test6.toml" \
  --clients "$clients" --seconds 20 --json "$restart" > /dev/null &
load=$!
sleep 10
kill -9 "$server"; wait "$server" 2>/dev/null || true
sleep 0.5
start "$port"
wait "$load"
cat "$restart"
node -e '
const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
const clients = Number(process.argv[2]);
const fail = [];
if (r.unresolved !== 0) fail.push(`${r.unresolved} students on another trajectory after the restart`);
if (!(r.reconnects >= clients)) fail.push(`${r.reconnects} reconnects for ${clients} students and a restart`);
if (!(r.common_step >= 1200)) fail.push(`the students reported no later step than ${r.common_step} in common`);
if (fail.length) { console.error("class-soak: FAILED: " + fail.join("; ")); process.exit(1); }
console.log(`class-soak: the server killed and restarted, ${clients} students back on one trajectory at step ${r.common_step} (${r.reconnects} reconnects)`);
' "$restart" "$clients"
