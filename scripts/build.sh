#!/usr/bin/env bash
# Builds everything into dist/: the Rust workspace (release), the three H∞ designs (K_w1
# tuned to 1000 N RMS force; records in dist/designs/, controllers in the controller FMU's
# resources), and the checked .fmu archives.
# DESIGNS_ARGS adds options of suspension-designs (e.g. "--fixed-kw1 300" for a quick
# development build without tuning).
#
# Platforms (docs/platforms.md): without options the FMUs carry binaries/linux64 only, built
# for glibc >= 2.17 with cargo-zigbuild (.venv, tests/requirements.txt); without zig it falls
# back to this machine's glibc and says so.
#   --all-platforms   also win64 and aarch64-linux (installs the Debian cross toolchains
#                     with apt-get if missing; cold builds take minutes each)
set -euo pipefail
cd "$(dirname "$0")/.."
all_platforms=0
for a in "$@"; do
  case $a in
    --all-platforms) all_platforms=1 ;;
    *) echo "usage: bash scripts/build.sh [--all-platforms]" >&2; exit 2 ;;
  esac
done
source scripts/platforms.sh
start=$(date +%s)
cargo build --release --workspace
embed_descriptions
# The designs are a deterministic function of the suspension-designs binary and its arguments:
# rerun only when either changed (a second build, e.g. --all-platforms after the host build,
# reuses them).
designs_args=(--resources "$target/fmu-resources/HinfController" --designs dist/designs
  --tradeoff dist/designs/occupants_tradeoff.json ${DESIGNS_ARGS:-})
stamp="$(sha256sum "$target/release/suspension-designs" | cut -d' ' -f1) ${designs_args[*]}"
outputs_exist() {
  for f in "$target/fmu-resources/HinfController/controllers.json" dist/designs/occupants_tradeoff.json \
           dist/designs/{passenger,seat,cog,occupants,passive}.json; do
    [ -f "$f" ] || return 1
  done
}
if [ -f dist/designs/.stamp ] && [ "$(cat dist/designs/.stamp)" = "$stamp" ] && outputs_exist; then
  echo "designs: up to date (dist/designs/.stamp)"
else
  rm -f dist/designs/.stamp
  "$target/release/suspension-designs" "${designs_args[@]}"
  echo "$stamp" > dist/designs/.stamp
fi
if [ $all_platforms = 1 ] && ! have_zigbuild; then
  bash scripts/setup-venv.sh
fi
pack=(--no-cargo)
check=()
if have_zigbuild; then
  t=$(date +%s); build_linux64; echo "linux64 (glibc 2.17) built in $(( $(date +%s) - t )) s"
  pack+=(--platform-dir "linux64=$target/platforms/linux64")
else
  echo "NOTICE: zig/cargo-zigbuild not in .venv (bash scripts/setup-venv.sh installs them):" >&2
  echo "NOTICE: binaries/linux64 is built against this machine's glibc, not the 2.17 baseline" >&2
  pack+=(--max-glibc any)
  check+=(--max-glibc any)
fi
if [ $all_platforms = 1 ]; then
  t=$(date +%s); build_win64; echo "win64 built in $(( $(date +%s) - t )) s"
  t=$(date +%s); build_aarch64; echo "aarch64-linux built in $(( $(date +%s) - t )) s"
  pack+=(--platform-dir "win64=$target/platforms/win64" --platform-dir "aarch64-linux=$target/platforms/aarch64-linux")
fi
cargo run --release --quiet -p packaging -- build "${pack[@]}"
# the SSP archive of the closed loop (both FMUs, connections, one parameter set per design)
if [ -x .venv/bin/python ]; then
  .venv/bin/python tests/cosim/ssp.py
fi
for f in dist/*.fmu; do
  cargo run --release --quiet -p packaging -- check "${check[@]}" "$f" > /dev/null
  echo "checked $f"
done
echo "build finished in $(( $(date +%s) - start )) s"
