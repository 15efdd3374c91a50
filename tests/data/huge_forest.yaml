# Hostile input (issue 18): 1e6 cubes per m² over 20 × 10 m would be 2e8 boxes (~14 GB). The
# forest cap (apps/sim/include/spatialchain/sim/limits.h) rejects it naming world.forest.density.
name: huge_forest
world:
  forest: {density: 1.0e6, size: [20, 10]}
task:
  kind: base_goal
  start: {base: [1, 5, 0]}
  goal: [19, 5]
