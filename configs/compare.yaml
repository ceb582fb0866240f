# cogwam-rl compare: paired comparison of evaluations (schema: cogwam_rl.algos.eval.compare_runs.CompareConfig)
evals: []          # evaluation folders of `cogwam-rl evaluate` (same tasks, variants and seeds)
names: []          # a label per evaluation (default: folder names)
baseline: ""       # default: the first
metric: success    # success (SR) | ssr | score
n_boot: 10000
seed: 0
ci: 0.95
out: ""            # markdown file ('' = print only)
