#!/usr/bin/env bash
# Re-fetches the vendored three.js files of orchestrator/assets/three/ (the 3-D view bundles
# them into every view.html) from the npm registry tarball, checking the tarball's and each
# file's sha256. Not needed to build: the files are committed. Usage: scripts/fetch-three.sh
set -euo pipefail
VERSION=0.169.0
TARBALL_SHA256=c86d0937570fb425d981e156ddf919c43dbc45d4e91fd7c8dd0de56723b3ec71
declare -A FILE_SHA256=(
  [build/three.module.min.js]=f7cee3c7533449a1505cc12cb5128b89e3d4fd3d7ea62b05f9f5464a217472ee
  [examples/jsm/controls/OrbitControls.js]=80efaadea4f8a636a65fb0bd08bfef62f3d93a0bb94e2e7500f23176c5c07f4e
)
cd "$(dirname "$0")/.."
dest=orchestrator/assets/three
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
curl -sSfL "https://registry.npmjs.org/three/-/three-$VERSION.tgz" -o "$tmp/three.tgz"
echo "$TARBALL_SHA256  $tmp/three.tgz" | sha256sum -c --quiet
members=(package/LICENSE)
for f in "${!FILE_SHA256[@]}"; do members+=("package/$f"); done
tar -xzf "$tmp/three.tgz" -C "$tmp" "${members[@]}"
for f in "${!FILE_SHA256[@]}"; do
  echo "${FILE_SHA256[$f]}  $tmp/package/$f" | sha256sum -c --quiet
  cp "$tmp/package/$f" "$dest/$(basename "$f")"
done
cp "$tmp/package/LICENSE" "$dest/LICENSE"
echo "three.js $VERSION in $dest"
