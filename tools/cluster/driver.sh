# The options both campaign drivers take (sourced by montecarlo-slurm and montecarlo-parallel;
# campaign.sh first). driver_parse "$@" sets out, seeds, shard_size, imgiv, retries, merge_only,
# driver_extra (the driver's own options, as --name value pairs it handles in driver_option) and
# montecarlo_args (everything after --).
driver_usage_common='  --out DIR          campaign folder (created; an existing one is resumed)
  --seeds A:B        seeds A .. B-1, as imgiv montecarlo
  --shard-size N     seeds per task (default 10)
  --imgiv PATH       the imgiv binary every task runs (default: imgiv on PATH, else build/tools/imgiv)
  --retries N        times a failed shard is run again (default 2)
  --merge-only       do not run anything: merge the complete shards (all must be complete)
  -- ARGS            imgiv montecarlo options (--duration, --modes, --p-hmi, ...), not --seeds/--out'

driver_default_imgiv() {
  if command -v imgiv >/dev/null; then command -v imgiv
  else echo "$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/build/tools/imgiv"; fi
}

driver_parse() {
  out="" seeds="" shard_size=10 imgiv="" retries=2 merge_only=0 montecarlo_args=()
  while (($#)); do
    case "$1" in
      --out) out=${2:?--out needs a folder}; shift 2 ;;
      --seeds) seeds=${2:?--seeds needs A:B}; shift 2 ;;
      --shard-size) shard_size=${2:?--shard-size needs N}; shift 2 ;;
      --imgiv) imgiv=${2:?--imgiv needs a path}; shift 2 ;;
      --retries) retries=${2:?--retries needs N}; shift 2 ;;
      --merge-only) merge_only=1; shift ;;
      --) shift; montecarlo_args=("$@"); break ;;
      -h|--help) driver_help; exit 0 ;;
      *) driver_option "$@" || campaign_die "unknown option '$1' (--help lists them)"; shift "$driver_consumed" ;;
    esac
  done
  [[ -n "$out" ]] || campaign_die "--out is required"
  [[ "$retries" =~ ^[0-9]+$ ]] || campaign_die "--retries '$retries': expected a count"
  if ((merge_only)); then
    campaign_load "$out"
  else
    [[ -n "$seeds" ]] || campaign_die "--seeds is required"
    campaign_write "$out" "${imgiv:-$(driver_default_imgiv)}" "$seeds" "$shard_size" "${montecarlo_args[@]}"
    campaign_load "$out"
  fi
}

# driver_run SUBMIT  -> runs `SUBMIT INDEX...` on the missing shards until none is missing or
# the retries are spent, then merges. SUBMIT returns when its tasks have ended.
driver_run() {
  local submit=$1 attempt missing start=$SECONDS
  if ((!merge_only)); then
    for ((attempt = 0; attempt <= retries; ++attempt)); do
      mapfile -t missing < <(campaign_missing "$out")
      ((${#missing[@]})) || break
      echo "$(basename "$0"): attempt $((attempt + 1)): ${#missing[@]} of $campaign_shards shards to run" >&2
      "$submit" "${missing[@]}" || true  # a failed task shows as a missing shard
    done
  fi
  campaign_merge "$out"
  echo "$(basename "$0"): campaign of $campaign_shards shards complete and merged into $out/montecarlo.json ($((SECONDS - start)) s)" >&2
}
