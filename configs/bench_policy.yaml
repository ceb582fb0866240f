# cogwam-rl bench policy (schema: cogwam_rl.algos.bench_policy.BenchPolicyConfig)
task: sequence_press
model: small
gates: [sync, "async:3", "async:10"]
checkpoint: ""      # a checkpoint adds the event gate (its own decision head)
steps: 30
seed: 0
out: results/bench_policy.json
