# Simulation settings (src/sim/config.rs documents each field; this file mirrors SimConfig::default()).
# Chosen by measurement: docs/physics.md has every setting tried with its figures;
# `duet-train bench physics --sim params/sim.yaml` reproduces the chosen row.
control_hz: 30.0          # policy / PD-target rate, Hz (the data rate)
physics_hz: 60.0          # physics steps per second (2 per control step)
substeps: 4               # rapier substeps per physics step: 1/240 s substeps
pgs_iterations: 8         # num_internal_pgs_iterations
stabilization_iterations: 1
armature_default: 0.1     # kg m^2 added about every axis of each non-root body not listed below
armature:                 # the arm chain gets MuJoCo's armature value so a free arm swings like MuJoCo's
  L_Shoulder: 0.02
  R_Shoulder: 0.02
  L_Elbow: 0.02
  R_Elbow: 0.02
  L_Wrist: 0.02
  R_Wrist: 0.02
  L_Hand: 0.02
  R_Hand: 0.02
friction: 1.0
self_collision: false
gravity: 9.81
