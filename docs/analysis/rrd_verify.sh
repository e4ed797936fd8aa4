#!/bin/bash
# Every recording a run saves must pass Rerun's own check. Runs the saving
# commands N times while a `grail sweep --jobs 2` loads the machine, and
# checks each file with `rerun rrd verify` (pip install rerun-sdk==0.36.3).
#
#   docs/analysis/rrd_verify.sh target/release 50 /tmp/rrd-check
#
# BIN is the folder holding grail and the role binaries (cargo build --release).
set -u
bin=$1; n=$2; dir=$3
rm -rf "$dir"; mkdir -p "$dir"
"$bin/grail" sweep --scenario interdependent --selectors c-grail,m-grail --seeds 101..130 \
    --jobs 2 --out "$dir/load" > "$dir/load.log" 2>&1 &
load=$!
verify() { rerun rrd verify "$1" > "$1.verify" 2>&1 && echo ok || echo FAIL; }
declare -A ok=() bad=()
count() { if [ "$2" = ok ]; then ok[$1]=$(( ${ok[$1]:-0} + 1 )); else bad[$1]=$(( ${bad[$1]:-0} + 1 )); fi; }
cat > "$dir/launch.toml" <<TOML
run = "rrd-check"
no_multicast = true
[[process]]
role = "selector"
listen = ["tcp/127.0.0.1:17447"]
[[process]]
role = "expert"
connect = ["tcp/127.0.0.1:17447"]
[[process]]
role = "sim"
connect = ["tcp/127.0.0.1:17447"]
TOML
for i in $(seq 1 "$n"); do
  # --rerun save=FILE
  "$bin/grail" run --scenario interdependent --selector m-grail --seed 1 --trials 60 \
      --out "$dir/q$i" --rerun save="$dir/q$i.rrd" > "$dir/q$i.log" 2>&1
  count save "$(verify "$dir/q$i.rrd")"
  # the default run.rrd
  "$bin/grail" run --scenario interdependent --selector m-grail --seed "$i" --trials 120 \
      --out "$dir/d$i" > "$dir/d$i.log" 2>&1
  count run.rrd "$(verify "$dir/d$i/run.rrd")"
  # the logger actor's save=FILE beside grail launch
  "$bin/grail-logger" --run rrd-check --connect tcp/127.0.0.1:17447 --no-multicast --trials 200 \
      --state "$dir/ls$i" --rerun save="$dir/l$i.rrd" > "$dir/logger$i.log" 2>&1 &
  logger=$!
  timeout 300 "$bin/grail" launch --file "$dir/launch.toml" --trials 200 --out "$dir/l$i" \
      > "$dir/launch$i.log" 2>&1
  timeout 60 tail --pid=$logger -f /dev/null
  count logger "$(verify "$dir/l$i.rrd")"
done
kill $load 2>/dev/null; wait $load 2>/dev/null
for k in save run.rrd logger; do
  echo "$k: ${ok[$k]:-0} verified, ${bad[$k]:-0} failed of $n"
done
