#!/usr/bin/env bash
# Installs the independent peers the protocol tests compare against (npm packages, exact versions pinned
# in each folder's package.json and package-lock.json). Idempotent; needs Node.js and npm and the npm
# registry. Without them the peer tests skip, saying why.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v npm >/dev/null 2>&1; then
  echo "install-peers: npm not found; the peer tests will skip" >&2
  exit 0
fi
for dir in modules/mavlink/test/peer modules/ardrone/test/peer; do
  stamp="$dir/node_modules/.skytrack-lock.sha256"
  want=$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
    echo "install-peers: $dir already installed"
    continue
  fi
  echo "install-peers: npm ci in $dir"
  if (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "$want" > "$stamp"
  else
    echo "install-peers: npm ci failed in $dir; its peer tests will skip" >&2
  fi
done
