# The ablations behind the README's design claims ("How the controller keeps going where a
# plain reactive controller stalls"): one factor at a time from the shipped controller, every
# cell on the same episodes (forest 0.4 / 0.7 × 3 pairs × reps, multifaceted × reps; the
# experiment's seeds). Full run: 10 cells × 140 episodes at reps 20 —
#   spatialchain ablate --grid data/ablations/design.yaml --jobs J --out out/design
#   spatialchain merge out/design --out out/design-table
# (or scripts/cluster/ablate-slurm.sh; README "Ablations").
name: design
protocols:
  - forest: {densities: [0.4, 0.7]}
  - multifaceted
reps: 20
seed_base: 1
baseline:
  name: shipped          # vertices form, keep_link_inside, keep_shift, both guides, ellipsoid, resume
cells:
  # Collision form: alpha's max over faces and the faces form's support function have kinks
  # that stall Newton-type solvers ("with alpha, alddp hit its iteration limit on most ticks").
  - {name: collision_form=alpha, set: {controller.collision_form: alpha}}
  - {name: collision_form=faces, set: {controller.collision_form: faces}}
  # Regions that keep the link inside: standing still stays feasible.
  - {name: keep_link_inside=false, set: {controller.keep_link_inside: false}}
  # A link inside the shift band: hold_at_link let a bracelet link creep through the band.
  - {name: band=hold_at_link, set: {controller.region_band_policy: hold_at_link}}
  # Local guide of the base carrot off ("without it the robot stops for good").
  - {name: base_guide=off, set: {controller.guide_distance: 0}}
  # Local guide of the tool carrot off ("the tool presses on the board's top for good").
  - {name: tool_guide=off, set: {controller.tool_guide: false}}
  # Region method: the local box instead of the ellipsoid method (Liu et al.).
  - {name: region_method=box, set: {controller.region_method: box}}
  # Cut-short solves: the next tick starts over instead of resuming the unfinished solve
  # (alddp still answers with its best feasible iterate).
  - {name: cut_short=restart, set: {controller.cut_short_resume: false}}
  # Base clearance off: arm links clear of the base at home get no plane off the base's box
  # (a shoulder ducking under a cube brought the wrist down on the base; the forest protocol's
  # scenario files ship it at 0.02 m, the multifaceted one without it).
  - {name: base_clearance=off, set: {controller.base_clearance: -1}}
