#!/usr/bin/env bash
# The main job: build the FMUs and the designs from a clean checkout, validate the FMUs with
# fmpy, and reproduce the paper's comparison (tables on the terminal, report/ with
# results.json, the figures and index.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup-venv.sh
bash scripts/build.sh
for f in dist/*.fmu; do
  .venv/bin/python -m fmpy validate "$f"
done
.venv/bin/suspension-reproduce --out report "$@"
