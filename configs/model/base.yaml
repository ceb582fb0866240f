# GPU: the paper's proportions scaled down (world stream narrower than the action stream, same depth)
name: base
d_model: 384
n_layers: 8
n_heads: 6
ffn_mult: 4
world_width: 256
action_width: 384
mot_layers: 8
mot_heads: 6
mot_head_dim: 64
n_world_queries: 16
teacher_dim: 64
image_patch: 8
