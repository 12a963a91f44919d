#!/usr/bin/env bash
# Multi-host over real network stacks: three network namespaces ("hosts")
# joined by veth pairs to a bridge in a fourth. hvd and an hvctl explore on
# host a, one hvsim on host b and one on host c, unicast discovery between
# the hosts' addresses. Passes when both simulators run the explored version;
# exits 77 (a skip for ctest) where namespaces cannot be made (not root, no
# CAP_NET_ADMIN, a container without them).
#   tests/netns_test.sh BIN_DIR
set -uo pipefail
bin=$(cd "${1:?usage: netns_test.sh BIN_DIR}" && pwd)
tag=hv$$
hub=${tag}hub
hosts=(a b c)
tmp=$(mktemp -d)
pids=()
cleanup() {
  local status=$?
  set +e
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null; done
  # Whatever still runs inside a namespace goes with it.
  for h in "${hosts[@]}"; do
    ip netns pids "$tag$h" 2>/dev/null | xargs -r kill -KILL 2>/dev/null
    ip netns del "$tag$h" 2>/dev/null
  done
  ip netns del "$hub" 2>/dev/null
  rm -rf "$tmp"
  exit "$status"
}
trap cleanup EXIT

if ! ip netns add "$hub" 2>"$tmp/err"; then
  echo "netns: skipped: cannot create network namespaces here ($(cat "$tmp/err"))"
  exit 77
fi
set -e
ip -n "$hub" link add br0 type bridge
ip -n "$hub" link set br0 up
i=1
for h in "${hosts[@]}"; do
  ip netns add "$tag$h"
  ip link add "${tag}$h" type veth peer name "${tag}${h}p"
  ip link set "${tag}$h" netns "$tag$h"
  ip link set "${tag}${h}p" netns "$hub"
  ip -n "$hub" link set "${tag}${h}p" master br0 up
  ip -n "$tag$h" addr add "10.77.0.$i/24" dev "${tag}$h"
  ip -n "$tag$h" link set "${tag}$h" up
  ip -n "$tag$h" link set lo up
  i=$((i + 1))
done
peers='<Peer address="10.77.0.1"/><Peer address="10.77.0.2"/><Peer address="10.77.0.3"/>'
uri() {  # the Cyclone configuration of host $1
  echo "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"${tag}$1\"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32</MaxAutoParticipantIndex><Peers>$peers</Peers></Discovery></Domain></CycloneDDS>"
}
on() {  # on HOST COMMAND...: runs it in that host's namespace with its configuration (as
        # this (sub)shell's process, so that its pid is the program's)
  local h=$1; shift
  exec ip netns exec "$tag$h" env CYCLONEDDS_URI="$(uri "$h")" "$@"
}
domain=7

on a "$bin/hvd" --domain $domain --store "$tmp/models.sqlite" 2> "$tmp/hvd.log" &
pids+=("$!")
on b "$bin/hvsim" --domain $domain --wait 120 --duration 2 --realtime > "$tmp/sim-b.jsonl" 2> "$tmp/sim-b.log" &
sim_b=$!; pids+=("$sim_b")
on c "$bin/hvsim" --domain $domain --wait 120 --duration 2 --realtime > "$tmp/sim-c.jsonl" 2> "$tmp/sim-c.log" &
sim_c=$!; pids+=("$sim_c")
(on a "$bin/hvctl" --domain $domain status --wait 30 > /dev/null)
(on a "$bin/hvctl" --domain $domain explore 2> "$tmp/explore.log")
for s in b c; do
  pid=$sim_b; [ $s = c ] && pid=$sim_c
  if ! wait "$pid"; then echo "netns: hvsim on host $s failed:" >&2; cat "$tmp/sim-$s.log" >&2; exit 1; fi
  if ! tail -1 "$tmp/sim-$s.jsonl" | grep -q '"version":1'; then
    echo "netns: hvsim on host $s did not run version 1" >&2; cat "$tmp/sim-$s.jsonl" >&2; exit 1
  fi
  echo "netns: host $s ($(sed -n 's/.*10\.77\.0\.\([0-9]\).*/10.77.0.\1/p' <<< "$(ip -n "$tag$s" -4 addr show)" | head -1)) ran version 1 from hvd on host a"
done
echo "netns: ok"
