# cogwam-rl validate: a checkpoint's validation metrics per task and split
# (schema: cogwam_rl.algos.bc.validate_checkpoint.ValidateConfig)
checkpoint: ""          # run folder or checkpoint folder (required)
data: []                # dataset folders; empty = the folders the checkpoint was trained on
tasks: []               # empty = the checkpoint's trained tasks
splits: [train, val]    # train vs val: a planner that memorised its episodes matches far better on train
frames: 128             # held-out frames for action MSE / reverse KL (per task and split)
samples: 4              # chunks drawn per frame for reverse KL
sigma: 0.1
decision_points: 512    # decision points for precision / recall / F1
generations: 200        # UPDATE points decoded greedily for the subtask match
batch_size: 64
seed: 0
threads: 0
device: cpu             # cpu | cuda | cuda:<i> | mps
out: ""                 # folder for validation.json and validation.md ("" = print only)
