# A KEEP/UPDATE gate trained by Stable-Baselines3 on GateEnv (cogwam_rl.algos.sb3_gate.SB3GateAlgo).
# The network is exported to safetensors (out/gate/, out/checkpoint/ with gate sb3:gate).
name: sb3
learner: PPO              # PPO | A2C | DQN
total_timesteps: 2048     # gate decisions, all tasks' envs together
net_arch: [64]
learning_rate: 3.0e-4
gamma: 0.99
n_steps: 128              # PPO / A2C rollout per env
batch_size: 64            # PPO / DQN minibatch
regen_cost: 0.05
stale_cost: 0.0
noop_cost: 0.0            # reward cost per UPDATE that wrote the carried state back unchanged
needless_cost: 0.0        # reward cost per UPDATE that no true stage change asked for (sim truth)
late_cost: 0.0            # reward cost per KEEP while a true stage change waits for its UPDATE (sim truth)
