# tests: well under 1M parameters
name: tiny
d_model: 64
n_layers: 2
n_heads: 4
ffn_mult: 2
world_width: 32
action_width: 64
mot_layers: 2
mot_heads: 4
mot_head_dim: 16
n_world_queries: 16
teacher_dim: 16
image_patch: 8
