#!/bin/bash
# Remove-one fine-tune ablation (2026-12-15, docs/results.md "Model -> Ablations"): from the
# shipped weights, 600 more steps of the shipped recipe with one of the paper's five losses
# or teacher forcing taken away; "full" is the control with nothing taken away.
#
#   bash docs/scripts/finetune_ablation.sh [OUT_DIR] [VARIANT ...]     (default: runs/ftabl, all seven)
#
# Then read each with
#   python -m lenscraft.train.report adherence --n 1000 --weights OUT_DIR/VARIANT/model.safetensors
# ~10 min per variant on one core of the 2-core CPU; two lanes in parallel took 45 min.
set -euo pipefail
out=${1:-runs/ftabl}
shift || true
variants=("$@")
[ ${#variants[@]} -gt 0 ] || variants=(full no_init no_rel no_speed no_clip no_cycle no_teacher)
init=$(python -c "from lenscraft.model.checkpoint import DEFAULT_WEIGHTS; print(DEFAULT_WEIGHTS)")
declare -A extra=(
  [full]="" [no_init]="--weights 0,8,20,50,5" [no_rel]="--weights 1,0,20,50,5"
  [no_speed]="--weights 1,8,0,50,5" [no_clip]="--weights 1,8,20,0,5"
  [no_cycle]="--weights 1,8,20,50,0" [no_teacher]="--no-teacher"
)
for v in "${variants[@]}"; do  # check every name before any training starts
  [ -v "extra[$v]" ] || { echo "unknown variant $v (full no_init no_rel no_speed no_clip no_cycle no_teacher)" >&2; exit 2; }
done
for v in "${variants[@]}"; do
  read -r -a x <<< "${extra[$v]}"
  OMP_NUM_THREADS=1 lenscraft train --data simulate --simulate-n 50000 --config small --motion-gate \
    --max-steps 600 --schedule-steps 50 --lr 2e-4 --val-every 200 --lr-schedule cosine \
    --field-dropout 0.1 --screen-weight 5 --motion-weight 20 --size-weight 10 \
    --init-weights "$init" "${x[@]}" --out "$out/$v"
done
