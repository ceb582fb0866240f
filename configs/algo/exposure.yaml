# DAgger over the Semantic State (cogwam_rl.algos.exposure.ExposureAlgo): roll out the policy with its own
# gate and predicted states, relabel every visited decision point with the env's truth and the scripted
# expert's chunk, train on a mix of on-policy and demonstration samples.
name: exposure
iterations: 8
num_envs: 10
frames_per_batch: 360       # replanning steps per iteration, all envs together
updates: 60                 # optimisation steps per iteration
batch_size: 32
lr: 1.0e-4
clip_norm: 1.0
weight_decay: 1.0e-8
online_ratio: 0.5           # on-policy share of each batch
buffer_size: 20000
offline_samples: 4096
data: []                    # demonstration folders; empty = generate demo_episodes per task into data/
demo_tasks: []              # tasks whose demos fill the offline share; empty = tasks (more = rehearsed)
demo_episodes: 20
demo_noise: 0.1
beta: 0.5                   # DAgger beta (expert executes the chunk with this probability)
beta_end: 0.0
beta_decay: 0.7
beta_schedule: linear       # fixed | linear | exp | adaptive
rho: 0.5                    # share of on-policy rows whose action branch sees the visited state
rho_lo: 0.1
rho_hi: 0.9
rho_schedule: fixed         # fixed | paper | adaptive
objective:
  lambda_world: 1.0
  lambda_sem: 1.0
  gen_on_keep: 0.25
train: all                  # all | semantic (sem_encoder + sem_planner; separate_semantic) | decision (head)
decision_labels: state      # state (UPDATE where the carried state is wrong) | stage (the oracle gate's)
checkpoint_every: 2
