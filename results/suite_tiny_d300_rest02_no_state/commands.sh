#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rest02_no_state (2-core CPU machine, 2026-12-19, tasks v2): the
# model.semantic=false baseline on the data and steps of results/suite_tiny_d300_rest02, for the issue's
# semantic target on that data. The run had the machine to itself (2 threads): 1515 s.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02       # see results/suite_tiny_d300_rest02_seed1/commands.sh
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_d300_rest02_no_state steps=11000 \
  threads=2 demo_episodes=300 data=[$D] model.relative_slots=true
N=results/suite_tiny_d300_rest02_no_state; R=$N/eval_noise0
Q=results/suite_tiny_d300_rest02/eval_noise0; S1=results/suite_tiny_d300_rest02_seed1/eval_noise0
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rest02_no_state gate=sync $E out=$R/sync   # 124 s
cogwam-rl compare evals=[$R/sync,$Q/event,$S1/event] names=[no_state,cogwam_seed0,cogwam_seed1] baseline=no_state \
  out=$N/semantic_noise0.md
cogwam-rl compare evals=[$R/sync,$Q/oracle_state,$S1/oracle_state] \
  names=[no_state,cogwam_seed0_oracle_state,cogwam_seed1_oracle_state] baseline=no_state \
  out=$N/semantic_oracle_state_noise0.md
# Does the no-state model stall on fill_box? (1 thread)
python results/suite_tiny_d300_close/fill_box_stall_probe.py $N/fill_box_stall_noise0.json 50 \
  runs/suite_tiny_d300_rest02_no_state:sync
# How the first fill_box grasp goes (2026-12-22, 1 thread per probe, two probes at a time; about 7 min per 50
# episodes with the machine to the probes): aim or recovery? The episodes of each run go into one file.
P=results/suite_tiny_d300_rest02_no_state/fill_box_grasp_probe.py
python $P /tmp/gp/b.json 50 results/suite_tiny_d300_rest02_no_state/checkpoint:sync expert &
python $P /tmp/gp/a.json 50 results/suite_tiny_d300_rest02/checkpoint:oracle_state \
  results/suite_tiny_d300_rest02_seed1/checkpoint:oracle_state &
wait
python $P /tmp/gp/d.json 50 results/suite_tiny_d300_rel_no_state/checkpoint:sync &
python $P /tmp/gp/c.json 50 results/suite_tiny_d300_rel/checkpoint:oracle_state &
wait
python - <<'PY'  # one file, in the order of the table
import json
out = {}
for f in "badc":
    out.update(json.load(open(f"/tmp/gp/{f}.json")))
out = {"expert": out.pop("expert"), **out}
json.dump(out, open("results/suite_tiny_d300_rest02_no_state/fill_box_grasp_noise0.json", "w"), indent=1)
PY
python $P --table $N/fill_box_grasp_noise0.md $N/fill_box_grasp_noise0.json
