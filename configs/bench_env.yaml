# cogwam-rl bench env (schema: cogwam_rl.envs.bench.BenchEnvConfig)
tasks: []
raw_steps: 20000
rounds: 30
pixel_steps: 600
expert_episodes: 10
image_size: 64
seed: 0
out: results/bench_env.json
