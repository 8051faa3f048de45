#!/bin/sh
# Runs every fuzz target for RUNS executions (default 10^6) with cargo-fuzz (nightly), two at a
# time, and prints one line per target: executions, seconds, and crash artifacts.
#   fuzz/run_all.sh [RUNS]
set -u
RUNS=${1:-1000000}
cd "$(dirname "$0")"
mkdir -p logs
run() {
    t=$1
    mkdir -p "corpus/$t"
    start=$(date +%s)
    cargo +nightly fuzz run "$t" -- -runs="$RUNS" -max_len=8192 -rss_limit_mb=2048 -timeout=20 \
        >"logs/$t.log" 2>&1
    rc=$?
    secs=$(( $(date +%s) - start ))
    execs=$(grep -o 'Done [0-9]* runs' "logs/$t.log" | grep -o '[0-9]*' | tail -1)
    crashes=$(ls "artifacts/$t" 2>/dev/null | wc -l)
    echo "$t runs=${execs:-?} secs=$secs exit=$rc crashes=$crashes"
}
targets=$(ls fuzz_targets | sed 's/\.rs$//')
set -- $targets
while [ $# -gt 0 ]; do
    run "$1" &
    if [ $# -gt 1 ]; then run "$2" & shift; fi
    wait
    shift
done
