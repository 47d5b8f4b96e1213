#!/usr/bin/env bash
# Fetches the ONNX Runtime shared library the learned sampler loads at run
# time (`ort` with `load-dynamic`, API 31) from the PyPI wheel
# onnxruntime==1.31.1 — the package registry is reachable where a CDN may
# not be. Idempotent: skips the download when the library is already there.
# Prints the library's path on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."

VERSION=1.31.1
DEST=vendor/onnxruntime
LIB="$DEST/libonnxruntime.so.$VERSION"

if [ -s "$LIB" ]; then
  echo "$PWD/$LIB"
  exit 0
fi

# The wheel for this machine's architecture (RRTFORMER_ORT_ARCH overrides
# `uname -m`, e.g. to fetch for another image). pip also accepts wheels for
# older glibc baselines than the tag named here.
arch="${RRTFORMER_ORT_ARCH:-$(uname -m)}"
case "$arch" in
  x86_64 | amd64) platform=manylinux_2_28_x86_64 ;;
  aarch64 | arm64) platform=manylinux_2_28_aarch64 ;;
  *)
    echo "fetch_onnxruntime.sh: no onnxruntime $VERSION Linux wheel for architecture '$arch'" \
      "(x86_64 and aarch64 only); build ONNX Runtime $VERSION yourself and set ORT_DYLIB_PATH" >&2
    exit 1
    ;;
esac

mkdir -p "$DEST"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 -m pip download --quiet --disable-pip-version-check --no-deps \
  --only-binary=:all: --platform "$platform" --python-version 3.11 \
  "onnxruntime==$VERSION" -d "$tmp" >&2
wheel="$(ls "$tmp"/onnxruntime-"$VERSION"-*.whl)"
python3 - "$wheel" "$LIB.partial" "$VERSION" <<'PY'
import shutil, sys, zipfile
wheel, out, version = sys.argv[1:]
member = f"onnxruntime/capi/libonnxruntime.so.{version}"
with zipfile.ZipFile(wheel) as z, z.open(member) as src, open(out, "wb") as dst:
    shutil.copyfileobj(src, dst)
PY
mv "$LIB.partial" "$LIB"
echo "$PWD/$LIB"
