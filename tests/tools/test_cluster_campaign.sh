#!/usr/bin/env bash
# The campaign scripts of tools/cluster run as a user runs them: a 2-task Slurm array on a
# single-node cluster started here (tools/cluster/local-slurm) and GNU parallel on this host,
# each on 2 seeds x 30 s, one shard failing once to be resubmitted; the merged counts must equal
# one local `imgiv montecarlo` of the same seeds. Exit 77 (skipped) without slurm-wlm, munge
# or parallel.
#   test_cluster_campaign.sh IMGIV SOURCE_DIR
set -euo pipefail
imgiv=$1
cluster="$2/tools/cluster"
python=/usr/bin/python3
for cmd in munged slurmctld slurmd sbatch parallel; do
  command -v "$cmd" >/dev/null || { echo "skipped: $cmd not installed (scripts/setup installs it)"; exit 77; }
done
tmp=$(mktemp -d)
trap '"$cluster/local-slurm" stop "$tmp/slurm-node" || true; rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
montecarlo_args=(--duration 30 --p-hmi 1e-3)

# The shard of seed 2 fails the first time it runs, as a node lost half-way would.
cat >"$tmp/flaky-imgiv" <<FLAKY
#!/usr/bin/env bash
if [[ " \$* " == *" --seeds 2:3 "* && ! -e "\$FLAKY_MARKER" ]]; then
  touch "\$FLAKY_MARKER"; echo "flaky-imgiv: failing once" >&2; exit 1
fi
exec "$imgiv" "\$@"
FLAKY
chmod +x "$tmp/flaky-imgiv"

# Equal counts, per mode and per seed (wall times and output folders aside).
same_counts() {
  "$python" - "$1" "$2" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
drop = {"wall_time_s", "out"}
strip = lambda rows: sorted(({k: v for k, v in r.items() if k not in drop} for r in rows),
                            key=lambda r: (r["mode"], r.get("seed", 0)))
for key in ("modes", "per_seed"):
    if strip(a[key]) != strip(b[key]):
        sys.exit(f"{key} differ:\n{json.dumps(strip(a[key]))}\n{json.dumps(strip(b[key]))}")
if len(a["per_seed"]) != 12: sys.exit(f"{len(a['per_seed'])} runs, expected 2 seeds x 6 modes")
PY
}

"$imgiv" montecarlo --seeds 1:3 --out "$tmp/local" "${montecarlo_args[@]}" >/dev/null

eval "$("$cluster/local-slurm" start "$tmp/slurm-node")"
export FLAKY_MARKER="$tmp/slurm-failed-once"
"$cluster/montecarlo-slurm" --out "$tmp/slurm" --seeds 1:3 --shard-size 1 --imgiv "$tmp/flaky-imgiv" \
  -- "${montecarlo_args[@]}" 2>"$tmp/slurm.err" || { cat "$tmp/slurm.err"; fail "montecarlo-slurm"; }
[[ -e "$FLAKY_MARKER" ]] || fail "the flaky shard never ran"
grep -q "attempt 2: 1 of 2 shards" "$tmp/slurm.err" || { cat "$tmp/slurm.err"; fail "the failed shard was not resubmitted alone"; }
same_counts "$tmp/slurm/montecarlo.json" "$tmp/local/montecarlo.json" || fail "Slurm campaign differs from the local run"
ls "$tmp/slurm/logs/"shard-*-job-*.log >/dev/null || fail "no task logs"

# Run again: nothing is submitted, the merge is the same.
"$cluster/montecarlo-slurm" --out "$tmp/slurm" --seeds 1:3 --shard-size 1 --imgiv "$tmp/flaky-imgiv" \
  -- "${montecarlo_args[@]}" 2>"$tmp/again.err"
! grep -q attempt "$tmp/again.err" || fail "a complete campaign was submitted again"
same_counts "$tmp/slurm/montecarlo.json" "$tmp/local/montecarlo.json" || fail "merge of a resumed campaign"
# Other settings in the same folder are refused.
if "$cluster/montecarlo-slurm" --out "$tmp/slurm" --seeds 1:4 --shard-size 1 --imgiv "$imgiv" \
    -- "${montecarlo_args[@]}" 2>"$tmp/other.err"; then fail "a different campaign was accepted"; fi
grep -q "holds another campaign" "$tmp/other.err" || { cat "$tmp/other.err"; fail "message"; }
"$cluster/local-slurm" stop "$tmp/slurm-node"

export FLAKY_MARKER="$tmp/parallel-failed-once"
"$cluster/montecarlo-parallel" --out "$tmp/parallel" --seeds 1:3 --shard-size 1 --sshlogin : \
  --imgiv "$tmp/flaky-imgiv" -- "${montecarlo_args[@]}" 2>"$tmp/parallel.err" ||
  { cat "$tmp/parallel.err"; fail "montecarlo-parallel"; }
[[ -e "$FLAKY_MARKER" ]] || fail "the flaky shard never ran under parallel"
same_counts "$tmp/parallel/montecarlo.json" "$tmp/local/montecarlo.json" || fail "parallel campaign differs from the local run"

for bad in "--seeds 3:1" "--seeds x" "--shard-size 0"; do
  # shellcheck disable=SC2086
  if "$cluster/montecarlo-parallel" --out "$tmp/bad" --seeds 1:3 $bad --imgiv "$imgiv" 2>/dev/null; then
    fail "accepted $bad"
  fi
done
echo "cluster campaigns: Slurm and GNU parallel equal the local run"
