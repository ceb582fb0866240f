# make quickstart: the main job (schema: cogwam_rl.algos.quickstart.QuickstartConfig).
# demos -> pretrain CogWAM and the no-state baseline -> closed-loop evaluation -> comparison.
out: runs/quickstart
tasks: [sequence_press]
model: tiny            # the issue names small: on 2 CPU cores small learns no presses in 20 min (see README)
steps: 3000            # per model; scale up with steps=..., tasks=[...], model=...
batch_size: 64
lr: 1.0e-3             # peak learning rate of every group (pretrain's default: 5e-4)
demo_episodes: 100
episodes: 20           # held-out evaluation seeds per task
seed: 0                # first held-out evaluation seed
train_seed: 0          # initialisation / batch seed of both pretraining runs
noise_scale: 0.0       # evaluation start noise: 0 = deterministic chunks, 1 = as trained (README: Training seeds)
gates: [sync, event, oracle]
workers: 10
video: true
max_steps: 0           # evaluation episode limit (0 = the task's own)
threads: 0
device: cpu            # cpu | cuda | cuda:<i> | mps (both trainings and the evaluations)
parallel_train: true   # the two models side by side, one core each
parallel_eval: true    # evaluations in single-thread processes (the baseline while CogWAM still trains)
