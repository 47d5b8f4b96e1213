#!/usr/bin/env bash
# Installs the OMPL peer's dependencies from Debian (idempotent) and builds
# bench/peers/build/ompl_peer.  Usage: bench/peers/setup.sh [--force]
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BUILD="$HERE/build"
PKGS=(libompl-dev nlohmann-json3-dev g++ pkg-config)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup.sh: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

mkdir -p "$BUILD"
SRC="$HERE/ompl_peer.cpp"
BIN="$BUILD/ompl_peer"
if [ "${1:-}" != "--force" ] && [ -x "$BIN" ] && [ "$BIN" -nt "$SRC" ]; then
  echo "setup.sh: $BIN is up to date" >&2
  exit 0
fi

if pkg-config --exists ompl 2>/dev/null; then
  OMPL_CFLAGS="$(pkg-config --cflags ompl)"
else
  OMPL_CFLAGS="-I/usr/include/ompl-1.5 -I/usr/include/eigen3"
fi
# libompl.so carries its own boost dependencies; pkg-config's --libs would ask
# for the boost *-dev symlinks, which libompl-dev does not pull in.
OMPL_LIBS="-lompl"
echo "setup.sh: compiling $BIN" >&2
# shellcheck disable=SC2086
g++ -std=c++17 -O2 -DNDEBUG -Wall -Wextra $OMPL_CFLAGS "$SRC" -o "$BIN.tmp" $OMPL_LIBS -lpthread
mv "$BIN.tmp" "$BIN"
echo "setup.sh: built $BIN" >&2
