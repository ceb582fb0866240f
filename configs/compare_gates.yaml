# cogwam-rl compare-gates (schema: cogwam_rl.algos.compare_gates.CompareGatesConfig)
# gates: a spec runs on every checkpoint; [label=]spec@checkpoint runs on that one ("saved" = its own gate)
checkpoints: [results/suite_tiny_v3_sep_seed0]   # tasks v3 (the best v3 checkpoint; the earlier results/ checkpoints lack fill_box v3's words)
gates: [sync, "async:3", event, oracle, oracle_state]   # async:3 ~ the paper's 1 Hz at 25 Hz / 10-step chunks
baseline: ""            # default: event on the first checkpoint
tasks: [sequence_press, handover, stack, fill_box, drawer]
variants: [std]
episodes: 50
seed: 0
workers: 5              # part of the cache key (cogwam-rl evaluate's results are re-used)
processes: 2            # gates evaluated side by side, one torch thread each
max_steps: 0
cache: runs/eval_cache
timelines: true
timeline_episodes: 1
n_boot: 10000
ci: 0.95
out: runs/compare_gates
