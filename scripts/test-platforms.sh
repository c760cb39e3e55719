#!/usr/bin/env bash
# Builds the FMUs for every platform into dist/ and runs each binary on its platform
# (docs/platforms.md): installs what it needs (apt-get, pip into .venv; idempotent), then
#   1. bash scripts/build.sh --all-platforms (linux64 glibc 2.17, win64, aarch64-linux;
#      packaging check of every binary)
#   2. tests/python/test_platforms.py with FMU_PLATFORMS_REQUIRED=1: embedded descriptions,
#      the 10 s closed loop of every design under Wine and qemu against linux64, the
#      resource URI forms under Wine and natively
#   3. the Rust tests of fmi-cs and fmu-plant and the unit tests of fmu-controller built for
#      aarch64-unknown-linux-gnu and run under qemu-aarch64 (FMU_QEMU_FULL=1: all of
#      fmu-controller's too)
# Prints the duration of each step.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/platforms.sh
ensure_apt rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 binutils-mingw-w64-x86-64 \
  gcc-aarch64-linux-gnu libc6-dev-arm64-cross wine64 qemu-user
bash scripts/setup-venv.sh
t=$(date +%s)
bash scripts/build.sh --all-platforms
echo "== all-platform build: $(( $(date +%s) - t )) s"
t=$(date +%s)
FMU_PLATFORMS_REQUIRED=1 .venv/bin/python -m pytest -q tests/python/test_platforms.py
echo "== platform tests (native, Wine, qemu): $(( $(date +%s) - t )) s"
t=$(date +%s)
# the descriptions of the build above: the FMU crates are not rebuilt for the tests
embed_descriptions
qemu_test() { aarch64_cargo test "$@"; }
# fmi-cs and fmu-plant whole; fmu-controller's unit tests (its ABI integration test re-synthesizes
# controllers, about 6 minutes under emulation: FMU_QEMU_FULL=1 runs it too; the controller's
# closed loop runs under qemu in test_platforms.py above)
qemu_test -p fmi-cs -p fmu-plant
if [ "${FMU_QEMU_FULL:-0}" = 1 ]; then
  qemu_test -p fmu-controller
else
  qemu_test -p fmu-controller --lib
fi
echo "== Rust tests of the FMU crates under qemu-aarch64: $(( $(date +%s) - t )) s"
