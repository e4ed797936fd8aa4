#!/bin/bash
# The viewer's pictures in README.md and docs/rerun.md, from fresh runs:
# experiment 2 (interdependent, M-GRAIL, seed 1) at its last trial
# (docs/img/viewer.png) and a run of its first 1000 trials, when the chain
# c -> f -> a is being learned (docs/img/viewer-mid.png).
#
#   docs/analysis/viewer_pictures.sh [BIN [WORK]]
#
# BIN is the folder holding grail (default target/release; cargo build
# --release --bin grail), WORK a scratch folder (default /tmp/grail-pictures)
# that keeps the runs, their recordings, every screenshot and the viewer's
# logs.
#
# Needs the viewer (and its Python package) at the rerun crate's version,
# ImageMagick, and Mesa's software Vulkan driver (lavapipe) where there is
# no GPU:
#
#   pip install rerun-sdk==0.36.3
#   apt-get install -y imagemagick mesa-vulkan-drivers
#
# Each recording (`--rerun save=FILE`: the arm's motion in every 10th trial,
# as when watching live; the 3D view shows the end of the last kept trial's
# reach) is checked with `rerun rrd verify`, then opened by a headless viewer
# (`rerun --headless`: no display needed) at 1600x1024 points with a fresh
# state (no blueprint kept from earlier sessions). The viewer loads a
# recording bit by bit, so the script asks it for a screenshot (over gRPC,
# rerun.experimental.ViewerClient) every few seconds until two in a row are
# the same pixel for pixel: the recording is then loaded and drawn whole. The
# viewer's own top bar (24 points, which on a machine without a GPU, or in
# Docker, carries a warning about it) is cut off, leaving 1600x1000.
set -euo pipefail
bin=${1:-target/release}
work=${2:-/tmp/grail-pictures}
img=$(cd "$(dirname "$0")/../img" && pwd)
# WORK is emptied first, but only if it is this script's (or empty).
if [ -e "$work" ] && [ ! -e "$work/.viewer_pictures" ] && [ -n "$(ls -A "$work")" ]; then
  echo "viewer_pictures: $work holds something else; name another WORK folder" >&2; exit 1
fi
rm -rf "$work"; mkdir -p "$work"; touch "$work/.viewer_pictures"
for tool in rerun python3 convert; do
  command -v "$tool" > /dev/null || { echo "viewer_pictures: $tool not found (see the comment at the top)" >&2; exit 1; }
done

run() { # NAME, then grail run's options
  local name=$1; shift
  "$bin/grail" run --scenario interdependent --selector m-grail --seed 1 --quiet \
      --out "$work/$name" --rerun save="$work/$name.rrd" "$@" > "$work/$name.log" 2>&1
  rerun rrd verify "$work/$name.rrd" > "$work/$name.verify" 2>&1 ||
    { echo "viewer_pictures: $work/$name.rrd fails rerun rrd verify:" >&2; cat "$work/$name.verify" >&2; exit 1; }
}
run end
run mid --trials 1000

shoot() { # NAME, the picture
  local name=$1 picture=$2 port=$((19876 + RANDOM % 1000)) try previous="" now settled=""
  mkdir -p "$work/state/$name" "$work/runtime"; chmod 700 "$work/runtime"
  XDG_DATA_HOME="$work/state/$name" XDG_CONFIG_HOME="$work/state/$name" \
    XDG_RUNTIME_DIR="$work/runtime" \
    rerun --headless --port "$port" --window-size 1600x1024 "$work/$name.rrd" \
      > "$work/$name.viewer.log" 2>&1 &
  local viewer=$!
  sleep 10
  for try in $(seq 1 40); do
    python3 - "$port" "$work/$name-$try.png" <<'PY' > /dev/null 2>&1 || true
import sys
from rerun.experimental import ViewerClient
ViewerClient(f"rerun+http://127.0.0.1:{sys.argv[1]}/proxy").save_screenshot(sys.argv[2])
PY
    if [ -s "$work/$name-$try.png" ]; then
      now=$(convert "$work/$name-$try.png" rgba:- | md5sum)
      if [ "$now" = "$previous" ]; then settled=yes; break; fi
      previous=$now
    fi
    sleep 5
  done
  # `rerun` (pip's entry point) runs the viewer as its child: stop both.
  pkill -TERM -P "$viewer" 2>/dev/null || true
  kill "$viewer" 2>/dev/null; wait "$viewer" 2>/dev/null || true
  if [ -z "$settled" ]; then
    echo "viewer_pictures: the viewer's picture of $name never settled ($work/$name-*.png)" >&2; exit 1
  fi
  if grep -E "ERROR|[Vv]alidation" "$work/$name.viewer.log"; then
    echo "viewer_pictures: the viewer reported errors on $name ($work/$name.viewer.log)" >&2; exit 1
  fi
  convert "$work/$name-$try.png" -crop 1600x1000+0+24 +repage -strip "$picture"
  echo "$picture from $work/$name.rrd (settled after $try screenshots)"
}
shoot end "$img/viewer.png"
shoot mid "$img/viewer-mid.png"
