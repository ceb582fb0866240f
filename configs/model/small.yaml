# CPU runs (2 cores)
name: small
d_model: 128
n_layers: 4
n_heads: 4
ffn_mult: 4
world_width: 96
action_width: 128
mot_layers: 4
mot_heads: 4
mot_head_dim: 32
n_world_queries: 16
teacher_dim: 32
image_patch: 8
