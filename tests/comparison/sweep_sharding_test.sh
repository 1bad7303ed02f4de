#!/usr/bin/env bash
# fj-sweep shards: two shards of a tiny sweep, merged, equal the unsharded run row for row and
# value for value; the shards are disjoint; merging refuses missing and duplicated trials.
set -euo pipefail
sweep=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
args=(--controllers nonadaptive,rigid_ct,singular_perturbation,feedback_linearization
      --trajectories paper,p2p --levels 0.1,0.3 --trials-per-cell 1 --duration 0.4 --settle 0.1
      --seed 7)
"$sweep" "${args[@]}" --out "$out/all.jsonl"
"$sweep" "${args[@]}" --shard 0/2 --out "$out/s0.jsonl"
"$sweep" "${args[@]}" --shard 1/2 --out "$out/s1.jsonl"
[ "$(wc -l < "$out/all.jsonl")" -eq 16 ] || { echo "expected 16 trials"; exit 1; }
[ "$(wc -l < "$out/s0.jsonl")" -eq 8 ] && [ "$(wc -l < "$out/s1.jsonl")" -eq 8 ] \
  || { echo "shards are not 8 + 8 trials"; exit 1; }
if grep -q '"trial":1,' "$out/s0.jsonl"; then echo "trial 1 in shard 0"; exit 1; fi
"$sweep" --merge "$out/merged.jsonl" "$out/s1.jsonl" "$out/s0.jsonl"
"$sweep" --merge "$out/all_sorted.jsonl" "$out/all.jsonl"
cmp "$out/merged.jsonl" "$out/all_sorted.jsonl" || { echo "merged shards differ from the unsharded run"; exit 1; }
cmp "$out/all.jsonl" "$out/all_sorted.jsonl" || { echo "unsharded rows not in trial order"; exit 1; }
# The trials differ (each has its own seed): 16 distinct theta_scale vectors.
[ "$(grep -o '"theta_scale":\[[^]]*\]' "$out/all.jsonl" | sort -u | wc -l)" -eq 16 ] \
  || { echo "trials share their random draws"; exit 1; }
# Another seed gives other draws.
"$sweep" "${args[@]/#7/8}" --out "$out/seed8.jsonl"
if cmp -s "$out/all.jsonl" "$out/seed8.jsonl"; then echo "--seed has no effect"; exit 1; fi
set +e
"$sweep" --merge "$out/x.jsonl" "$out/s0.jsonl" 2> "$out/err1"; rc1=$?
"$sweep" --merge "$out/x.jsonl" "$out/s0.jsonl" "$out/s0.jsonl" "$out/s1.jsonl" 2> "$out/err2"; rc2=$?
set -e
[ "$rc1" -eq 2 ] && grep -q "8 of 16 trials present" "$out/err1" || { echo "incomplete merge: $rc1 $(cat "$out/err1")"; exit 1; }
[ "$rc2" -eq 2 ] && grep -q "appears twice" "$out/err2" || { echo "duplicate merge: $rc2 $(cat "$out/err2")"; exit 1; }
echo "fj-sweep sharding ok"
