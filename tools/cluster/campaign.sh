# A Monte Carlo campaign split into shards of seeds, shared by the drivers montecarlo-slurm and
# montecarlo-parallel and by the task montecarlo-shard (sourced, not run).
#
# A campaign folder holds:
#   campaign.env                the campaign: imgiv binary, seeds, shard size, montecarlo options
#   shards/seeds-A-B/           one shard's `imgiv montecarlo --seeds A:B --out` (complete shards only)
#   shards/seeds-A-B.partial/   a shard being run (or one whose task died)
#   logs/                       the tasks' output
#   montecarlo.json, runs/ ...  the merged campaign (`imgiv montecarlo --merge`)
# A shard is complete when its montecarlo.json exists: the task writes into .partial and renames
# it at the end, so a task killed half-way leaves no complete-looking shard behind.

campaign_die() { echo "$(basename "$0"): $*" >&2; exit 2; }

# campaign_parse_seeds A:B  -> sets seeds_begin, seeds_end (B exclusive, as imgiv montecarlo).
campaign_parse_seeds() {
  [[ "$1" =~ ^([0-9]+):([0-9]+)$ ]] || campaign_die "--seeds '$1': expected A:B (integers, B > A)"
  seeds_begin=${BASH_REMATCH[1]}
  seeds_end=${BASH_REMATCH[2]}
  ((seeds_end > seeds_begin)) || campaign_die "--seeds '$1': B must be greater than A"
}

# campaign_write DIR IMGIV SEEDS SHARD_SIZE MONTECARLO_ARGS...  -> DIR/campaign.env. A folder that
# already holds a campaign must hold the same one: its shards would otherwise be merged with
# shards of other settings.
campaign_write() {
  local dir=$1 imgiv=$2 seeds=$3 size=$4
  shift 4
  [[ "$size" =~ ^[1-9][0-9]*$ ]] || campaign_die "--shard-size '$size': expected a positive integer"
  campaign_parse_seeds "$seeds"
  [[ -x "$imgiv" ]] || campaign_die "--imgiv '$imgiv': not an executable file"
  local arg
  for arg in "$@"; do
    case "$arg" in
      --seeds|--seeds=*|--out|--out=*|--merge|--merge=*)
        campaign_die "'$arg' is set by the campaign; give --seeds and --out to this script instead" ;;
    esac
  done
  mkdir -p "$dir/shards" "$dir/logs"
  local env_file="$dir/campaign.env" new
  new=$(printf 'campaign_imgiv=%q\n' "$(readlink -f "$imgiv")"
        printf 'campaign_seeds_begin=%q\ncampaign_seeds_end=%q\ncampaign_size=%q\n' "$seeds_begin" "$seeds_end" "$size"
        printf 'campaign_montecarlo_args=('; (($#)) && printf ' %q' "$@"; printf ' )\n')
  if [[ -f "$env_file" ]]; then
    [[ "$new" == "$(cat "$env_file")" ]] ||
      campaign_die "$dir holds another campaign (campaign.env differs); use a new --out"
  else
    printf '%s\n' "$new" >"$env_file"
  fi
}

# campaign_load DIR  -> campaign_imgiv, campaign_seeds_begin, campaign_seeds_end, campaign_size,
# campaign_montecarlo_args, campaign_shards (number of shards).
campaign_load() {
  [[ -f "$1/campaign.env" ]] || campaign_die "$1: no campaign.env (not a campaign folder)"
  campaign_montecarlo_args=()
  # shellcheck disable=SC1091
  source "$1/campaign.env"
  campaign_shards=$(((campaign_seeds_end - campaign_seeds_begin + campaign_size - 1) / campaign_size))
}

# campaign_shard_seeds INDEX  -> shard_begin, shard_end and shard_name (its folder under
# shards/) of shard INDEX (0-based).
campaign_shard_seeds() {
  ((0 <= $1 && $1 < campaign_shards)) || campaign_die "shard $1: the campaign has shards 0..$((campaign_shards - 1))"
  shard_begin=$((campaign_seeds_begin + $1 * campaign_size))
  shard_end=$((shard_begin + campaign_size))
  ((shard_end <= campaign_seeds_end)) || shard_end=$campaign_seeds_end
  shard_name="seeds-$shard_begin-$shard_end"
}

campaign_shard_dir() { campaign_shard_seeds "$2"; echo "$1/shards/$shard_name"; }

# campaign_missing DIR  -> the indices of the shards without a montecarlo.json, one a line.
campaign_missing() {
  local i
  for ((i = 0; i < campaign_shards; ++i)); do
    [[ -f "$(campaign_shard_dir "$1" "$i")/montecarlo.json" ]] || echo "$i"
  done
}

# campaign_merge DIR  -> DIR/montecarlo.json from every shard (all must be complete).
campaign_merge() {
  local missing
  missing=$(campaign_missing "$1" | tr '\n' ' ')
  [[ -z "$missing" ]] || campaign_die "shards not complete: ${missing% } (their logs: $1/logs/)"
  local -a files=()
  local i
  for ((i = 0; i < campaign_shards; ++i)); do files+=("$(campaign_shard_dir "$1" "$i")/montecarlo.json"); done
  "$campaign_imgiv" montecarlo --out "$1" --merge "${files[@]}"
}
