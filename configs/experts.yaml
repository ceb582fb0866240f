# cogwam-rl experts: expert and random-policy success tables
# (schema: cogwam_rl.envs.expert_eval.ExpertCheckConfig)
tasks: []
variants: [std, rand]
episodes: 100          # from reset, per task and variant
perturbed: 50          # per perturbation kind (random start, mid-stage): 100 perturbed episodes in all
random_episodes: 20    # uniformly random policy
seed_offset: 0
noise_std: 0.0
out: results/experts.json
