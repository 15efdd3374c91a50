protocols: [forest]
reps: 1
cells:
  - name: typo
    set: {controller.guide_distance: far}
