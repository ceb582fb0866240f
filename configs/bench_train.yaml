# cogwam-rl bench train (schema: cogwam_rl.algos.bench_train.BenchTrainConfig)
model: tiny
tasks: []            # empty = all five
data: []             # empty = demo_episodes per task, generated once (data/demos-all-std-<n>-noise0.1)
demo_episodes: 10
batch_size: 64
rhos: [0.0, 0.5]     # scheduled-sampling shares (0: the first 60% of a run; 0.5: its last step)
impls: [explicit, sdpa]   # attention implementations; the first is the speed-up's reference
blocks: 8            # timed blocks per implementation and rho, implementations taking turns
steps_per_block: 5
warmup: 3
threads: 1
device: cpu            # cpu | cuda | cuda:<i> | mps
seed: 0
out: results/bench_train.json
