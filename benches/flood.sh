#!/usr/bin/env bash
# Issue 21's flood: PATCH latency while 500 clients send the costliest request the light budget
# admits (an exact explanation of a 15-relation star: 2^15 coalitions, just under
# explain::cost::LIGHT; 16 relations would be heavy). Needs oha and jq; figures in BENCHMARKS.md.
#   benches/flood.sh BINARY PORT [CLIENTS]
set -u
BIN=$1; PORT=$2; CLIENTS=${3:-500}
DIR=$(mktemp -d)
$BIN serve --database "$DIR/bench.db" --listen 127.0.0.1:$PORT --max-connections 2048 \
  --max-connections-per-client 2048 > "$DIR/server.log" 2>&1 &
PID=$!
trap 'kill $PID 2>/dev/null; wait $PID 2>/dev/null; rm -rf "$DIR"' EXIT
for _ in $(seq 50); do curl -sf 127.0.0.1:$PORT/readyz >/dev/null && break; sleep 0.2; done
ID=$(curl -s 127.0.0.1:$PORT/v1/sessions -H 'content-type: application/json' -d '{"framework":"frailty-repeat","active":["CG4","CG5","CR3","T3"],"preferences":{"caregiver":{"r":"+","not_r":"-"},"care_recipient":{"r":"-","not_r":"+"}}}' | jq -r .id)
python3 - "$DIR/star.json" <<'PY'
import json, sys
k = 15
args = [{"id": "o", "base_score": 0.5}] + [{"id": f"s{i}", "base_score": 0.3 + 0.1 * (i % 5)} for i in range(k)]
rels = [{"type": "attack" if i % 2 == 0 else "support", "from": f"s{i}", "to": "o"} for i in range(k)]
json.dump({"arguments": args, "relations": rels, "explain": True, "topics": ["o"]}, open(sys.argv[1], "w"))
PY
run() { oha --no-tui "$@" 2>/dev/null | grep -E "Requests/sec|50.00%|99.00%|\[[0-9]+\]" | tr -s ' ' | tr '\n' ' '; echo; }
patch() { run -z 15s -c 4 -q 200 -m PATCH -H 'content-type: application/json' -d '{"base_scores":{"CG4":0.7}}' "http://127.0.0.1:$PORT/v1/sessions/$ID"; }
echo -n "one star explained alone: "; run -n 200 -c 1 -m POST -H 'content-type: application/json' -D "$DIR/star.json" "http://127.0.0.1:$PORT/v1/evaluate"
echo -n "patch@200/s, quiet: "; patch
oha --no-tui -z 25s -c "$CLIENTS" -m POST -H 'content-type: application/json' -D "$DIR/star.json" \
  "http://127.0.0.1:$PORT/v1/evaluate" > "$DIR/flood.txt" 2>/dev/null &
FLOOD=$!
sleep 3
echo -n "patch@200/s, during the flood of $CLIENTS: "; patch
wait $FLOOD
echo -n "the flood itself: "; grep -E "Requests/sec|50.00%|99.00%|\[[0-9]+\]" "$DIR/flood.txt" | tr -s ' ' | tr '\n' ' '; echo
