# cogwam-rl teacher: pretrain the frozen pixel teacher (schema: cogwam_rl.algos.teacher.TeacherConfig)
tasks: []
episodes: 4
every: 5
image_size: 64
teacher_dim: 16
patch: 8
steps: 300
batch_size: 32
lr: 0.001
out: results/teacher/pixel_teacher.safetensors
