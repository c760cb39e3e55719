#!/usr/bin/env bash
# Toolchains and builds of the FMU libraries for every shipped platform (sourced by
# scripts/build.sh and scripts/test-platforms.sh; see docs/platforms.md):
#   linux64        x86_64-unknown-linux-gnu.2.17 through cargo-zigbuild (PyPI ziglang +
#                  cargo-zigbuild in .venv): glibc >= 2.17
#   win64          x86_64-pc-windows-gnu with Debian's Rust (rustc-web, cargo-web,
#                  rust-web-src: -Zbuild-std) and gcc-mingw-w64-x86-64 as linker
#   aarch64-linux  aarch64-unknown-linux-gnu.2.17 with Debian's Rust (-Zbuild-std) through
#                  cargo-zigbuild: glibc >= 2.17
# Each library is stripped into $target/platforms/<folder>/ for packaging.
# Target directories: $target/<rust target>/ (linux64, cargo's own layout) and
# ${WIN64_TARGET_DIR:-$target/win64}, ${AARCH64_TARGET_DIR:-$target/aarch64-linux}.

target=${CARGO_TARGET_DIR:-target}
FMU_PACKAGES=(-p fmu-plant -p fmu-controller)
# Debian's toolchain by its full path: rustup's cargo and rustc come first on PATH
DEB_CARGO=/usr/bin/cargo
DEB_RUSTC=/usr/bin/rustc

# apt packages, installed only if missing (idempotent)
ensure_apt() {
  local missing=()
  for p in "$@"; do
    dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "installing ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo=sudo
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
  fi
}

# zig and cargo-zigbuild from PyPI (tests/requirements.txt) in .venv; 0 if usable
have_zigbuild() {
  [ -x .venv/bin/cargo-zigbuild ] && .venv/bin/python -m ziglang version >/dev/null 2>&1
}

zigbuild() {
  PATH="$PWD/.venv/bin:$PATH" .venv/bin/cargo-zigbuild zigbuild "$@"
}

stage() { # stage FOLDER STRIP FILE...
  local folder=$1 strip=$2
  shift 2
  mkdir -p "$target/platforms/$folder"
  for f in "$@"; do
    "$strip" --strip-unneeded -o "$target/platforms/$folder/$(basename "$f")" "$f"
  done
}

build_linux64() {
  zigbuild --release --target x86_64-unknown-linux-gnu.2.17 "${FMU_PACKAGES[@]}"
  local d="$target/x86_64-unknown-linux-gnu/release"
  stage linux64 strip "$d/libfmu_plant.so" "$d/libfmu_controller.so"
}

build_win64() {
  ensure_apt rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 binutils-mingw-w64-x86-64
  local d=${WIN64_TARGET_DIR:-$target/win64}
  RUSTC=$DEB_RUSTC RUSTDOC=/usr/bin/rustdoc RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR="$d" \
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc \
    $DEB_CARGO build --release -Zbuild-std=std,panic_unwind --target x86_64-pc-windows-gnu "${FMU_PACKAGES[@]}"
  d="$d/x86_64-pc-windows-gnu/release"
  stage win64 x86_64-w64-mingw32-strip "$d/fmu_plant.dll" "$d/fmu_controller.dll"
}

# aarch64_cargo SUBCOMMAND ARGS...: cargo-zigbuild SUBCOMMAND (zigbuild, test) --release for
# aarch64-unknown-linux-gnu.2.17 with Debian's rustc and -Zbuild-std (cargo-zigbuild calls the
# cargo first on PATH: Debian's), in one target directory, so that the tests under qemu
# (scripts/test-platforms.sh) reuse the std and dependency builds of the FMU build; test
# binaries run under qemu-aarch64 with the Debian cross sysroot.
aarch64_cargo() {
  local sub=$1
  shift
  PATH="$PWD/.venv/bin:/usr/bin:$PATH" RUSTC=$DEB_RUSTC RUSTC_BOOTSTRAP=1 \
    CARGO_TARGET_DIR="${AARCH64_TARGET_DIR:-$target/aarch64-linux}" \
    CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L /usr/aarch64-linux-gnu" \
    .venv/bin/cargo-zigbuild "$sub" --release -Zbuild-std=std,panic_unwind \
    --target aarch64-unknown-linux-gnu.2.17 "$@"
}

build_aarch64() {
  ensure_apt rustc-web cargo-web rust-web-src binutils-aarch64-linux-gnu
  aarch64_cargo zigbuild "${FMU_PACKAGES[@]}"
  local d="${AARCH64_TARGET_DIR:-$target/aarch64-linux}/aarch64-unknown-linux-gnu/release"
  stage aarch64-linux aarch64-linux-gnu-strip "$d/libfmu_plant.so" "$d/libfmu_controller.so"
}
