#!/usr/bin/env bash
# Runs the DRL baselines of case B (paper section 7.2, table sensitivity), sequentially and
# under `nice -n 19` (one training process, one torch thread: the machine is shared):
#   TD3 and SAC x seeds 0, 1, 2 at zeta_energy = 0.5 (LongiControl's setting), then
#   TD3 at zeta_energy in {0, 0.1, 0.25, 1, 2} with seed 0; 50 000 steps each.
# A run whose results JSON already says "finished": true is skipped (set FORCE=1 to redo it),
# so the script can be restarted after an interruption.
# Usage (from anywhere): bash bench/drl/run_all.sh   [PYTHON=python3] [STEPS=50000]
set -u
cd "$(dirname "$0")/../.."
PYTHON="${PYTHON:-python3}"
STEPS="${STEPS:-50000}"
RESULTS=bench/drl/results
mkdir -p "$RESULTS"

runs=(
  "td3 0.5 0" "sac 0.5 0" "td3 0.5 1" "sac 0.5 1" "td3 0.5 2" "sac 0.5 2"
  "td3 0 0" "td3 0.1 0" "td3 0.25 0" "td3 1 0" "td3 2 0"
)
failed=0
for r in "${runs[@]}"; do
  read -r algo zeta seed <<<"$r"
  out="$RESULTS/${algo}_zeta${zeta}_seed${seed}.json"
  if [ "${FORCE:-0}" != 1 ] && [ -f "$out" ] && grep -q '"finished": true' "$out"; then
    echo "$(date -u +%FT%TZ) skip $out (finished)"
    continue
  fi
  echo "$(date -u +%FT%TZ) start $algo zeta=$zeta seed=$seed steps=$STEPS"
  if nice -n 19 "$PYTHON" bench/drl/train.py --algo "$algo" --seed "$seed" \
      --zeta-energy "$zeta" --steps "$STEPS"; then
    echo "$(date -u +%FT%TZ) done $out"
  else
    echo "$(date -u +%FT%TZ) FAILED $algo zeta=$zeta seed=$seed (exit $?)"
    failed=$((failed + 1))
  fi
done
echo "$(date -u +%FT%TZ) all runs ended, $failed failed"
exit "$failed"
