# cogwam-rl demos: scripted-expert demonstrations (schema: cogwam_rl.envs.demos.DemosConfig)
tasks: []              # empty = all tasks
variants: [std]
episodes: 50           # seeds attempted per task and variant (from the demonstration seed range)
workers: 2
noise_std: 0.0         # DART-style noise on the executed action; the clean action is recorded
rest_jitter: 0.0       # idle arms rest at a random offset from home (m), redrawn every stage; 0 = at home
close_perturb: 0.0     # rate per step of shutting an open, low gripper for 8-20 executed steps (labels clean)
obs_mode: state        # or state+pixels
image_size: 64
val_fraction: 0.1      # every 10th episode goes to the validation split
shard_episodes: 10     # unit of resumption
replan_interval: 10
out: data/demos
