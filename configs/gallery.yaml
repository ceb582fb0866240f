# cogwam-rl gallery: every task's cameras to PNG (schema: cogwam_rl.envs.gallery.GalleryConfig)
tasks: []          # empty = all tasks
variant: std
size: 256          # image side (pixels)
seed: 0
mid_steps: 45      # expert steps before the second (mid-episode) row of the montage
out: docs/gallery
