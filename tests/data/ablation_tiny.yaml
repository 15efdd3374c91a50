# A tiny ablation grid for the CLI tests: 3 cells × 3 forest episodes of 3 ticks, solves
# without a time limit (deterministic).
name: tiny
protocols:
  - forest: {densities: [0.4], reps: 1}
max_steps: 3
set: {controller.enforce_period: false}
axes:
  controller.collision_form: [alpha, faces]
