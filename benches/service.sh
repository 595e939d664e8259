#!/usr/bin/env bash
# The "Service" figures of BENCHMARKS.md: oha against a release binary on loopback (needs oha and jq).
# $1 = binary, $2 = port, $3 = label; extra args for serve in $4
set -u
BIN=$1; PORT=$2; LABEL=$3; EXTRA=${4:-}
DB=$(mktemp -d)/bench.db
$BIN serve --database $DB --listen 127.0.0.1:$PORT $EXTRA > /dev/null 2>&1 &
PID=$!
for i in $(seq 50); do curl -sf 127.0.0.1:$PORT/readyz >/dev/null && break; sleep 0.2; done
ID=$(curl -s 127.0.0.1:$PORT/v1/sessions -H 'content-type: application/json' -d '{"framework":"frailty-repeat","active":["CG4","CG5","CR3","T3"],"preferences":{"caregiver":{"r":"+","not_r":"-"},"care_recipient":{"r":"-","not_r":"+"}}}' | jq -r .id)
run() { oha --no-tui "$@" 2>/dev/null | grep -E "Requests/sec|50.00%|99.00%|\[200\]|\[[0-9]+\]" | tr -s ' ' | tr '\n' ' '; echo; }
echo "== $LABEL $EXTRA"
echo -n "healthz: "; run -z 8s -c 16 http://127.0.0.1:$PORT/healthz
echo -n "decision?explain: "; run -z 8s -c 16 "http://127.0.0.1:$PORT/v1/sessions/$ID/decision?explain=true"
echo -n "decision: "; run -z 8s -c 16 "http://127.0.0.1:$PORT/v1/sessions/$ID/decision"
echo -n "patch@200/s: "; run -z 15s -c 4 -q 200 -m PATCH -H 'content-type: application/json' -d '{"base_scores":{"CG4":0.7}}' "http://127.0.0.1:$PORT/v1/sessions/$ID"
kill $PID; wait $PID 2>/dev/null
