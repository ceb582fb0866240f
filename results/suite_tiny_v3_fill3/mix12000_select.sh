#!/usr/bin/env bash
# Checkpoint selection, step 2 of 2 (after mix12000_steps.sh): the saved steps 8500-12000 of the mix12000
# training, each evaluated with `event` on sequence_press and fill_box over evaluation seeds 100-149, against
# the mix12000 no-state model (mix12000_no_state.sh) on the same seeds; select_steps.py picks the step with
# the largest smallest margin (the rule fixed before the candidates ran). The chosen step is then reported on
# seeds 0-49 and 50-99, which the selection never saw: `event` on the suite against both no-state models,
# `sync` and `oracle` on seeds 0-49. The evaluations ran one at a time after the training, the machine to
# itself.
set -euo pipefail
S=results/suite_tiny_v3_fill3; C=runs/suite_tiny_v3_mix12000_steps; O=$S/mix12000_steps; P=$S/select_seed100
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"; T="tasks=[sequence_press,fill_box]"
mkdir -p $O
cogwam-rl --no-progress evaluate checkpoint=$S/mix12000_no_state/checkpoint gate=sync $E $T seed=100 \
  out=$P/no_state
for step in 8500 9000 9500 10000 10500 11000 11500 12000; do
  cogwam-rl --no-progress evaluate checkpoint=$C/checkpoints/step_$step gate=event $E $T seed=100 out=$P/step_$step
done
python $S/select_steps.py $P $P/no_state $O/select_seed100.md | tee $O/select_seed100.log
K=$(tail -n 1 $O/select_seed100.log | sed 's/^chosen: //')
N=mix12000_step$K
mkdir -p $O/checkpoint && cp $C/checkpoints/step_$K/{model.safetensors,policy.json,tokenizer.json} $O/checkpoint/
cp $C/{config.yaml,summary.json} $O/ && cp $C/plots/training.png $O/
for first in 0 50; do
  R=$S/eval_noise0_seed$first; NS=$R/no_state
  cogwam-rl --no-progress evaluate checkpoint=$C/checkpoints/step_$K gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/mix12000_no_state,$R/${N}_event,$R/mix12000_event] \
    names=[mix12000_no_state,$N,mix12000] baseline=mix12000_no_state out=$O/vs_own_no_state_seed${first}_noise0.md
  cogwam-rl compare evals=[$NS,$R/${N}_event,$R/mix12000_event] names=[fill3_no_state,$N,mix12000] \
    baseline=fill3_no_state out=$O/vs_no_state_seed${first}_noise0.md
done
R=$S/eval_noise0_seed0
for gate in oracle sync; do
  cogwam-rl --no-progress evaluate checkpoint=$C/checkpoints/step_$K gate=$gate $E out=$R/${N}_$gate
done
cogwam-rl compare evals=[$R/${N}_sync,$R/${N}_event,$R/${N}_oracle] names=[sync,event,oracle] baseline=sync \
  out=$O/gates_noise0.md
cogwam-rl compare evals=[$R/${N}_oracle,$R/${N}_event,$R/${N}_sync] names=[oracle,event,sync] baseline=oracle \
  metric=regen out=$O/regen_noise0.md
# Added after the rest had run (and run alone): the committed mix12000 checkpoint (the first draw of training
# seed 0) on the selection seeds, to tell the seed sets apart from the two draws.
cogwam-rl --no-progress evaluate checkpoint=$S/mix12000/checkpoint gate=event $E $T seed=100 out=$P/mix12000_event
cogwam-rl compare evals=[$P/no_state,$P/step_12000,$P/mix12000_event] names=[mix12000_no_state,rerun_step12000,mix12000] \
  baseline=mix12000_no_state out=$O/select_seed100_vs_first_draw.md
