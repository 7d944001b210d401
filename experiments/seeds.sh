# Sourced by the experiment scripts: the seeds of experiments/seeds.toml, one role each.
#   REPORT_SEED   every results table's evaluation episodes (no choice reads them)
#   DEV_SEED      the episodes every choice is made on (screening, tuning, defaults)
#   REPORT_EPISODES  episodes per strategy of a report evaluation
# and PROVENANCE, `pursuit provenance`'s record of $bin (refused when $bin was built from
# uncommitted code; experiments/provenance.py), which `tagged` rows and run folders carry.
seeds_file=$(dirname "${BASH_SOURCE[0]}")/seeds.toml
seed_of() { # SECTION KEY
  awk -v section="[$1]" -v key="$2" '$0 == section {f = 1; next} /^\[/ {f = 0} f && $1 == key {print $3; exit}' "$seeds_file"
}
REPORT_SEED=$(seed_of report eval_seed)
REPORT_EPISODES=$(seed_of report episodes)
DEV_SEED=$(seed_of development eval_seed)
export REPORT_SEED REPORT_EPISODES DEV_SEED
if [ -n "${bin:-}" ] && [ -z "${PROVENANCE:-}" ]; then
  PROVENANCE=$(python3 "$(dirname "${BASH_SOURCE[0]}")/provenance.py" "$bin")
  export PROVENANCE
fi
