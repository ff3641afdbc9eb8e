#!/usr/bin/env bash
# Counts, for each run folder given, the layer cycles in dq.csv where the enforced choice differs
# from the previous cycle of the same trial. The enforced choice of a cycle is the best
# alternative when the layer enforced it, "none" otherwise. The first five columns of dq.csv
# (trial,cycle,t,dq,enforced) never hold a comma, so splitting on commas is exact for them and
# for `best` (an alternative label: a location name or `H@0.25`).
#
#   ethical-layer run scenarios/ --trials 20 --out /tmp/runs
#   scripts/enforcement-changes.sh /tmp/runs/*/
set -euo pipefail
for dir in "$@"; do
  awk -F, -v name="$(basename "$dir")" '
    NR == 1 { next }
    {
      choice = ($5 == "true") ? $6 : "none"
      if (NR > 2 && $1 == trial && choice != last) changes++
      trial = $1; last = choice
    }
    END { printf "%s %d\n", name, changes + 0 }
  ' "$dir/dq.csv"
done
