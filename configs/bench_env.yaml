# cogwam-rl bench env (schema: cogwam_rl.envs.bench.BenchEnvConfig)
tasks: []
raw_steps: 20000
state_steps: 3000
pixel_steps: 600
expert_episodes: 10
image_size: 64
seed: 0
out: results/bench_env.json
