# cogwam-rl compare: paired comparison of evaluations (schema: cogwam_rl.algos.eval.compare_runs.CompareConfig)
evals: []          # evaluation folders of `cogwam-rl evaluate` (same tasks, variants and seeds)
names: []          # a label per evaluation (default: folder names)
baseline: ""       # default: the first
metric: success    # success (SR) | ssr | score | a numeric episode field (e.g. regen)
solved_by_all: false  # only the episodes every evaluation solved (the gate's cost where acting works)
per_task: true     # a second table per task and variant (the metric and its paired difference)
n_boot: 10000
seed: 0
ci: 0.95
out: ""            # markdown file ('' = print only)
