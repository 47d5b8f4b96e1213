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

mkdir -p "$DEST"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 -m pip download --quiet --disable-pip-version-check --no-deps \
  --only-binary=:all: --platform manylinux_2_28_x86_64 --python-version 3.11 \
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
