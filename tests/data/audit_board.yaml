# A thin board across the base's path (tests/apps: `spatialchain audit` CLI tests).
name: audit_board
world:
  obstacles:
    - {center: [1.0, 0.0, 0.5], size: [0.01, 2.0, 1.0], label: board}
task:
  kind: base_goal
  start: {base: [-2.0, 0.0, 0.0]}
  goal: [3.0, 0.0]
