# cogwam-rl envs: the tasks with their stage checklists (schema: cogwam_rl.envs.catalog.EnvsConfig)
tasks: []
seed: 0      # the episode whose instruction and checklist are printed
