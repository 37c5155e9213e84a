#!/usr/bin/env bash
# Screenshots of a replay page in headless Chromium (Debian's `chromium`,
# installed if missing), with the browser's console on stderr.
#
#   scripts/replay_screenshot.sh REPLAY.html OUT_PREFIX [SECONDS ...]
#
# writes OUT_PREFIX-t<SECONDS>.png for each time (default 5 and 30) and
# OUT_PREFIX-t<SECONDS>.log with the browser's output; exits non-zero if
# the page logged an error. Not part of .ci/run.
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: $0 REPLAY.html OUT_PREFIX [SECONDS ...]" >&2
  exit 2
fi
page=$(realpath "$1")
prefix=$2
shift 2
times=("$@")
[ ${#times[@]} -gt 0 ] || times=(5 30)

if ! command -v chromium >/dev/null 2>&1; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium
fi

status=0
for t in "${times[@]}"; do
  profile=$(mktemp -d)
  log="$prefix-t$t.log"
  chromium --headless=new --no-sandbox --disable-gpu --use-angle=swiftshader \
    --enable-unsafe-swiftshader --enable-logging=stderr --v=0 \
    --disable-background-networking --disable-component-update --disable-sync \
    --no-first-run --user-data-dir="$profile" --window-size=1280,800 \
    --virtual-time-budget=8000 --screenshot="$prefix-t$t.png" \
    "file://$page#t=$t" >"$log" 2>&1 || status=1
  rm -rf "$profile"
  if grep -E 'CONSOLE.*(Error|error)|Uncaught' "$log" >/dev/null; then
    echo "console errors at t=$t:" >&2
    grep -E 'CONSOLE|Uncaught' "$log" >&2
    status=1
  fi
  echo "$prefix-t$t.png"
done
exit $status
