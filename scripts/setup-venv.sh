#!/usr/bin/env bash
# Creates .venv with the pinned Python packages of tests/requirements.txt and this repository's
# tools (tools/pyproject.toml, the package suspension_tools: suspension-reproduce,
# suspension-study) as an editable install, so that an edit of tools/src takes effect without
# reinstalling (idempotent: reinstalls when either file changed).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
stamp=.venv/.requirements.sha
want=$(cat tests/requirements.txt tools/pyproject.toml | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  .venv/bin/pip install --quiet --disable-pip-version-check -r tests/requirements.txt
  .venv/bin/pip install --quiet --disable-pip-version-check -e tools
  echo "$want" > "$stamp"
fi
