#!/usr/bin/env bash
# The whole benchmark: writes bench/results.json and bench/RESULTS.md.
#   1. bench/run.py: the FMUs through their C ABI (native dlopen harness), the closed loop,
#      fmpy, callgrind profiles (a few minutes);
#   2. bench/synthesis.py: our H-infinity synthesis against SLICOT on the paper's plants and on
#      random plants, and the design pipeline (≈ 10 minutes with control.hinfsyn (SB10AD);
#      bench/synthesis.json is folded into results.json under "synthesis").
# usage: bash bench/run.sh [--fmu-only | --synthesis-only] [run.py options]
#        BENCH_SYNTHESIS_ARGS="--reuse-hinfsyn bench/synthesis.json" bash bench/run.sh
# Uses the FMUs in dist/ and the binaries of $CARGO_TARGET_DIR (or target/); build them with
# scripts/build.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
[ -x "$PY" ] || PY=python3
fmu=1
syn=1
args=()
for a in "$@"; do
    case "$a" in
        --fmu-only) syn=0 ;;
        --synthesis-only) fmu=0 ;;
        *) args+=("$a") ;;
    esac
done
if [ "$fmu" = 1 ]; then
    "$PY" bench/run.py "${args[@]+"${args[@]}"}"
fi
if [ "$syn" = 1 ]; then
    # shellcheck disable=SC2086
    "$PY" bench/synthesis.py ${BENCH_SYNTHESIS_ARGS:-}
fi
