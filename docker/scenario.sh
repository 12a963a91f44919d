#!/usr/bin/env bash
# The compose scenario (docker/compose.yaml) without containers, as ctest runs
# it: hvd on the built-in default scene, two hvsim subscribed before any model
# exists, an hvctl explore. Passes when the explore succeeds, both simulators
# receive and run the explored version, and every process exits 0. All
# processes run on a private domain over loopback and are killed on any exit.
#   docker/scenario.sh [BIN_DIR]
set -euo pipefail
bin=${1:-build/bin}
domain=${HV_DOMAIN:-$((210 + $$ % 20))}
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
export CYCLONEDDS_URI='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>64</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'

"$bin/hvd" --domain "$domain" --store "$tmp/models.sqlite" 2> "$tmp/hvd.log" &
hvd=$!; pids+=("$hvd")
for i in 1 2; do
  "$bin/hvsim" --domain "$domain" --wait 120 --duration 3 --realtime > "$tmp/sim$i.jsonl" 2> "$tmp/sim$i.log" &
  pids+=("$!")
done
sims=("${pids[1]}" "${pids[2]}")
"$bin/hvctl" --domain "$domain" status --wait 30 >/dev/null
"$bin/hvctl" --domain "$domain" explore
for i in 1 2; do
  if ! wait "${sims[$((i - 1))]}"; then
    echo "scenario: hvsim $i failed:" >&2; cat "$tmp/sim$i.log" >&2; exit 1
  fi
  if ! tail -1 "$tmp/sim$i.jsonl" | grep -q '"scene":"default","version":1'; then
    echo "scenario: hvsim $i did not run version 1:" >&2; cat "$tmp/sim$i.jsonl" "$tmp/sim$i.log" >&2
    exit 1
  fi
  echo "scenario: hvsim $i ran $(grep -c '"object"' "$tmp/sim$i.jsonl") objects of version 1"
done
kill -TERM "$hvd"
if ! wait "$hvd"; then echo "scenario: hvd did not exit 0:" >&2; cat "$tmp/hvd.log" >&2; exit 1; fi
echo "scenario: ok"
