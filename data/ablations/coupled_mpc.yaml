# The Coupled-MPC baseline's full protocols (issue #13) as a grid, so that the ≈ 12 CPU-hours
# they take on a 2-core machine can be split: every shard is a separate process (and machine),
#   spatialchain ablate --grid data/ablations/coupled_mpc.yaml --shard K/N --jobs 1 --out out/cmpc-K
#   spatialchain merge out/cmpc-* --out out/cmpc-table
# Cells: ours (shipped) beside Coupled-MPC with ipopt (the paper's setting) on the same
# episodes. Cost here: ≈ 0.13–0.16 s a Coupled-MPC tick, up to 2 400 ticks an episode.
name: coupled_mpc
protocols:
  - forest: {densities: [0.4, 0.7]}
  - multifaceted
reps: 20
seed_base: 1
baseline:
  name: shipped
cells:
  - {name: coupled-mpc/ipopt, set: {controller.id: coupled-mpc, controller.backend: ipopt}}
