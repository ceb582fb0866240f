# cogwam-rl graft: the semantic path of one separate_semantic checkpoint on the action stream of another
# (schema: cogwam_rl.graft.GraftConfig)
semantic: ""       # run or checkpoint folder: its sem_encoder + sem_planner (gate and state writer) are taken
action: ""         # run or checkpoint folder: everything else (encoder, planner, world-action model, stats)
out: ""            # the new checkpoint folder (required)
overwrite: false   # replace a checkpoint already at out
