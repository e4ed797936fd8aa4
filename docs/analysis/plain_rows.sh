#!/usr/bin/env bash
# The rows of docs/preregistered/plain.md: the tuned plain algorithm, the
# default, and the default's changes added one at a time (forward) and
# taken away one at a time (leave-one-out), swept on experiment 2.
#
#   plain_rows.sh GRAIL OUT SEEDS     run every row into OUT/<row>/interdependent
#   plain_rows.sh --analyse OUT       print the table
#
# The tuned plain settings are read from OUT/tune/chosen.txt
# (docs/analysis/tune_plain.py).
set -euo pipefail

rows() {
  # name|flags (space separated --set values); "P" rows start from the tuned
  # plain algorithm, "D" rows from the default.
  local tau alpha
  tau=$(grep -o 'selector.tau=[^ ]*' "$1/tune/chosen.txt" | cut -d= -f2)
  alpha=$(grep -o 'selector.alpha=[^ ]*' "$1/tune/chosen.txt" | cut -d= -f2)
  cat <<EOF
P-base|
P+absolute|competence.absolute=true
P+prior|competence.prior="best"
P+skill|competence.progress="skill"
P+novelty|selector.novelty=0.1
P+temperature|selector.temperature="relative" selector.tau=0.5
P+alpha|selector.alpha=0.3
P+standstill|selector.standstill="terminal"
P+planning|selector.planning=10
P+replay|expert.replay=30
D-base|
D-absolute|competence.absolute=false
D-prior|competence.prior="zero"
D-skill|competence.progress="step"
D-noise_floor|competence.noise_floor=0
D-unlit_cost|competence.unlit_cost=0
D-settle|competence.settle_above=0
D-novelty|selector.novelty=0
D-temperature|selector.temperature="fixed" selector.tau=$tau
D-alpha|selector.alpha=$alpha
D-standstill|selector.standstill="bootstrap"
D-planning|selector.planning=0
D-replay|expert.replay=0
EOF
}

if [[ "${1:-}" == "--analyse" ]]; then
  out=$2
  A="$(dirname "$0")/claims.py"
  echo "| row | C-GRAIL epochs to 1.0 | M-GRAIL epochs to 1.0 | M / C |"
  echo "|---|---|---|---|"
  while IFS='|' read -r name _; do
    s="$out/$name/interdependent"
    t=$(python3 "$A" table "$s" --milestone overall_100 --selectors c-grail,m-grail)
    c=$(echo "$t" | awk -F'|' '$2 ~ /c-grail/ {print "median" $5 ", IQM" $6}')
    m=$(echo "$t" | awk -F'|' '$2 ~ /m-grail/ {print "median" $5 ", IQM" $6}')
    r=$(python3 "$A" ratio "$s" --milestone overall_100 --a m-grail --b c-grail | awk -F'|' '{print $5 ";" $6}')
    echo "| $name | $c | $m | $r |"
  done < <(rows "$out")
  for base in P-base D-base; do
    s="$out/$base"
    echo
    echo "$base, experiment 1:"
    python3 "$A" table "$s/contextual" --unit trial --milestone all_learned --selectors random,grail,c-grail
    python3 "$A" table "$s/contextual" --milestone wasted --selectors random,grail,c-grail | tail -3
    python3 "$A" ratio "$s/contextual" --unit trial --milestone all_learned --a c-grail --b grail
    python3 "$A" ratio "$s/contextual" --unit trial --milestone all_learned --a c-grail --b random
    echo "$base, experiment 2:"
    python3 "$A" table "$s/interdependent" --milestone overall_100 --selectors random,c-grail,m-grail
    python3 "$A" ratio "$s/interdependent" --milestone overall_100 --a m-grail --b random
    python3 "$A" ratio "$s/interdependent" --milestone learned:a --a m-grail --b c-grail
  done
  exit 0
fi

grail=$1 out=$2 seeds=$3
read -r -a plain < "$out/tune/chosen.txt"
while IFS='|' read -r name flags; do
  base=()
  [[ $name == P* ]] && base=(--preset paper "${plain[@]}")
  sets=()
  for f in $flags; do sets+=(--set "$f"); done
  selectors=c-grail,m-grail
  [[ $name == *-base || $name == *replay ]] && selectors=random,c-grail,m-grail
  "$grail" sweep --scenario interdependent --selectors "$selectors" --seeds "$seeds" \
    "${base[@]}" "${sets[@]}" --out "$out/$name/interdependent" > /dev/null
  if [[ $name == *-base ]]; then
    "$grail" sweep --scenario contextual --selectors random,grail,c-grail --seeds "$seeds" \
      "${base[@]}" "${sets[@]}" --out "$out/$name/contextual" > /dev/null
  fi
  echo "$name done"
done < <(rows "$out")
