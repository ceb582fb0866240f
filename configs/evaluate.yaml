# cogwam-rl evaluate: closed-loop evaluation (schema: cogwam_rl.algos.eval.EvalConfig)
checkpoint: ""          # run folder or checkpoint folder (required)
tasks: []               # empty = the checkpoint's trained tasks (policy.json extra.tasks), else all
variants: [std]
gate: event             # sync, async:<n>, event[:<p>], oracle, oracle_state, never
episodes: 50            # seeds per task and variant
seed: 0                 # first index into the evaluation seed range [3e6, 4e6)
workers: 4              # envs side by side, one batched policy call per replanning step
parallel: false         # ParallelEnv workers instead of in-process envs
max_steps: 0            # control-step limit per episode (0 = the task's)
out: ""                 # "" = runs/eval/<checkpoint name>_<gate>
cache: runs/eval_cache  # episode records re-used across runs ("" = off)
video: false
video_episodes: 1       # per task and variant: videos (with video=true) and timeline PNGs
video_size: 192
timelines: true
device: cpu
noise_scale: 1.0      # flow-matching start noise (1 = as trained, 0 = deterministic chunks)
expert_beta: 0.0      # share of steps the scripted expert acts (1 = a diagnostic: the policy only keeps its state)
replan_interval: 0    # control steps per replanning step (0 = the checkpoint's, the one it was trained for)
flow_steps: 0         # Euler steps per action chunk (0 = the checkpoint's fm_inference_steps)
threads: 1              # torch threads (0 = torch's default)
