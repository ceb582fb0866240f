# PPO on the KEEP/UPDATE gate (cogwam_rl.algos.ppo_gate.PPOGateAlgo). Only the decision head and a value
# head train. budget > 0 = the budgeted variant (Lagrange multiplier on the per-UPDATE cost).
name: ppo_gate
iterations: 40
num_envs: 10
frames_per_batch: 360     # replanning steps per iteration, all envs together (10 envs x 36 steps)
epochs: 4
minibatch: 64
lr: 3.0e-4
value_lr: 1.0e-3
clip_epsilon: 0.2
gamma: 0.99
lmbda: 0.95
entropy_coeff: 0.01
critic_coeff: 0.5
max_grad_norm: 1.0
kl_coef: 0.1              # KL(gate || pretrained gate) on the stored features
value_hidden: 64
temperature: 1.0          # > 1: the pretrained decision head's logits divided by it (softer sampling,
                          # same event decisions); the KL reference is the softened head
regen_cost: 0.05          # reward cost per UPDATE (stage progress: +1 per stage, +1 on success)
stale_cost: 0.0           # reward cost per KEEP while the carried subtask is not the true one
noop_cost: 0.0            # reward cost per UPDATE that wrote the carried state back unchanged
needless_cost: 0.0        # reward cost per UPDATE that no true stage change asked for (sim truth)
late_cost: 0.0            # reward cost per KEEP while a true stage change waits for its UPDATE (sim truth)
dense_scale: 0.0
budget: 0.0               # > 0: target regenerations per episode (Lagrange multiplier replaces regen_cost)
lagrange_lr: 0.05
lagrange_max: 2.0
parallel: false           # envs in ParallelEnv workers (the policy dominates the cost on 2 cores)
checkpoint_every: 5
