#!/usr/bin/env bash
# One 2^16-point (0,2)-sequence by a staircase of `tmsnets sequence build` stages: 2^12 points, then 2^14
# and 2^16, each stage started from the last one and keeping every level below it at a fraction of the
# smallest r_k the last stage reached above level 8 (--keep K:R). 0.75 first; when the new levels stay
# stuck (below 0.8 of that floor) the stage is rerun at 0.65, then 0.55. A floor near the start's value
# freezes the prefix and the new levels cannot climb; one below it leaves room (data README, "Staircase").
#
#   scripts/sequence-staircase.sh NAME SEED [START]
#
# START: a 256-point sequence whose 8 levels are held (--hold 8: the early family starts from short-m8's
# images); without it the first stage starts from Sobol' scrambled by SEED. Writes NAME-{12,14,16}.npy and
# .json (the `--json` summaries). MOVES="moves at 2^12, 2^14, 2^16" (default 47400000 40000000 250000000).
# Every stage is seeded and counted in moves, so the same arguments give the same files.
set -euo pipefail
name=$1; seed=$2; start=${3:-}
read -r -a moves <<< "${MOVES:-47400000 40000000 250000000}"
T=${TMSNETS:-tmsnets}; P=${PYTHON:-python3}
held() { [ -n "$start" ] && echo --hold 8 || true; }
# The smallest r_k of a stage's result from level FROM + 1 on.
minr() { $P -c "import json,sys; r=json.load(open(sys.argv[1]))['results'][0]['r']; print(min(r[int(sys.argv[2]):]))" "$@"; }

if [ ! -s "$name-12.json" ]; then
  first=(); [ -n "$start" ] && first=(--start "$start" $(held))
  $T sequence build --m 12 --moves "${moves[0]}" --seed "$seed" --threads 1 "${first[@]}" -o "$name-12.npy" --json > "$name-12.json" 2>/dev/null
fi
prev=12
for i in 1 2; do
  M=$((12 + 2 * i))
  cyc=(); [ $M = 16 ] && cyc=(--cycle 4000000)
  reached=$(minr "$name-$prev.json" 8)
  for f in 0.75 0.65 0.55; do
    keep=$($P -c "print(f'{$reached * $f:.4f}')")
    $T sequence build --m $M --moves "${moves[$i]}" --seed "$seed" --threads 1 "${cyc[@]}" --start "$name-$prev.npy" $(held) \
        --keep "$prev:$keep" --checkpoint "$name-$M.ck" -o "$name-$M.npy" --json > "$name-$M.json" 2>/dev/null
    got=$(minr "$name-$M.json" $prev)
    echo "$name M=$M keep $prev:$keep ($f of $reached): new levels $got"
    $P -c "import sys; sys.exit(0 if $got >= 0.8 * $keep else 1)" && break
    rm -f "$name-$M.ck"
  done
  prev=$M
done
