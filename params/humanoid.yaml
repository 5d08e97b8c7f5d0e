# duet's own SMPL-topology humanoid (docs/design.md section 3).
#
# Frame: z-up, x-forward, y-left (REP 103). The rest pose is a T-pose facing +x with every local rotation
# the identity, so each body's frame is axis-aligned with the world at rest and `offset` is simply the
# vector from the parent's joint to this body's joint.
#
# Dimensions: body height 1.70 m, segment lengths and mass fractions from published anthropometry
# (de Leva 1996, "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters", J. Biomech. 29(9),
# male table; Winter 2009, "Biomechanics and Motor Control of Human Movement", 4th ed., table 4.1).
# Not taken from any SMPL model file. Total mass 69.74 kg.
#
# Units: metres, kilograms, radians, N m/rad (kp), N m s/rad (kd), N m (torque_limit).
# PD gains: the PHC table (docs/physics.md): hip, knee, ankle 800/80; toe 500/50;
# torso, spine, chest 1000/100; neck, head, thorax, shoulder, elbow 500/50; wrist, hand 300/30.
# Torque limits are this project's choice: sized so that the gains above saturate only for errors
# beyond ~0.5 rad on the legs and trunk and ~0.4 rad on the arms.
#
# Each body: `parent` (absent for the root), `offset`, `mass`, optional `inertia`
# ([ixx, iyy, izz, ixy, ixz, iyz] about the centre of mass; derived from the shapes as a uniform solid
# when absent), `shapes` (collision and mass geometry, in the body frame), and for every non-root body a
# `joint` with three hinge DoFs `<Body>_x|y|z` (intrinsic x, then y, then z: R = Rx Ry Rz, MuJoCo's order
# for three hinges in one body).
name: duet_smpl_170
height: 1.70
bodies:
  - name: Pelvis
    offset: [0.0, 0.0, 0.96]   # initial root height above the ground in the rest pose
    mass: 8.0
    shapes:
      - capsule: { from: [0.0, -0.07, -0.02], to: [0.0, 0.07, -0.02], radius: 0.09 }

  - name: L_Hip
    parent: Pelvis
    offset: [0.0, 0.085, -0.07]
    mass: 9.9
    shapes:
      - capsule: { from: [0.0, 0.0, -0.06], to: [0.0, 0.0, -0.35], radius: 0.065 }
    joint: { x: [-1.2, 1.2], y: [-2.2, 0.7], z: [-1.2, 1.2], kp: 800, kd: 80, torque_limit: 500 }
  - name: L_Knee
    parent: L_Hip
    offset: [0.0, 0.0, -0.41]
    mass: 3.0
    shapes:
      - capsule: { from: [0.0, 0.0, -0.05], to: [0.0, 0.0, -0.35], radius: 0.05 }
    joint: { x: [-0.3, 0.3], y: [-0.1, 2.6], z: [-0.4, 0.4], kp: 800, kd: 80, torque_limit: 500 }
  - name: L_Ankle
    parent: L_Knee
    offset: [0.0, 0.0, -0.41]
    mass: 0.8
    shapes:
      - box: { center: [0.04, 0.0, -0.025], half_extents: [0.09, 0.045, 0.045] }
    joint: { x: [-0.7, 0.7], y: [-1.0, 1.0], z: [-0.7, 0.7], kp: 800, kd: 80, torque_limit: 400 }
  - name: L_Toe
    parent: L_Ankle
    offset: [0.14, 0.0, -0.05]
    mass: 0.16
    shapes:
      - box: { center: [0.03, 0.0, 0.0], half_extents: [0.03, 0.045, 0.02] }
    joint: { x: [-0.3, 0.3], y: [-1.2, 0.6], z: [-0.3, 0.3], kp: 500, kd: 50, torque_limit: 150 }

  - name: R_Hip
    parent: Pelvis
    offset: [0.0, -0.085, -0.07]
    mass: 9.9
    shapes:
      - capsule: { from: [0.0, 0.0, -0.06], to: [0.0, 0.0, -0.35], radius: 0.065 }
    joint: { x: [-1.2, 1.2], y: [-2.2, 0.7], z: [-1.2, 1.2], kp: 800, kd: 80, torque_limit: 500 }
  - name: R_Knee
    parent: R_Hip
    offset: [0.0, 0.0, -0.41]
    mass: 3.0
    shapes:
      - capsule: { from: [0.0, 0.0, -0.05], to: [0.0, 0.0, -0.35], radius: 0.05 }
    joint: { x: [-0.3, 0.3], y: [-0.1, 2.6], z: [-0.4, 0.4], kp: 800, kd: 80, torque_limit: 500 }
  - name: R_Ankle
    parent: R_Knee
    offset: [0.0, 0.0, -0.41]
    mass: 0.8
    shapes:
      - box: { center: [0.04, 0.0, -0.025], half_extents: [0.09, 0.045, 0.045] }
    joint: { x: [-0.7, 0.7], y: [-1.0, 1.0], z: [-0.7, 0.7], kp: 800, kd: 80, torque_limit: 400 }
  - name: R_Toe
    parent: R_Ankle
    offset: [0.14, 0.0, -0.05]
    mass: 0.16
    shapes:
      - box: { center: [0.03, 0.0, 0.0], half_extents: [0.03, 0.045, 0.02] }
    joint: { x: [-0.3, 0.3], y: [-1.2, 0.6], z: [-0.3, 0.3], kp: 500, kd: 50, torque_limit: 150 }

  - name: Torso
    parent: Pelvis
    offset: [0.0, 0.0, 0.09]
    mass: 5.5
    shapes:
      - capsule: { from: [0.0, -0.06, 0.06], to: [0.0, 0.06, 0.06], radius: 0.08 }
    joint: { x: [-0.7, 0.7], y: [-0.8, 0.8], z: [-0.7, 0.7], kp: 1000, kd: 100, torque_limit: 600 }
  - name: Spine
    parent: Torso
    offset: [0.0, 0.0, 0.12]
    mass: 5.5
    shapes:
      - capsule: { from: [0.0, -0.07, 0.04], to: [0.0, 0.07, 0.04], radius: 0.085 }
    joint: { x: [-0.7, 0.7], y: [-0.8, 0.8], z: [-0.7, 0.7], kp: 1000, kd: 100, torque_limit: 600 }
  - name: Chest
    parent: Spine
    offset: [0.0, 0.0, 0.07]
    mass: 8.0
    shapes:
      - capsule: { from: [0.0, -0.09, 0.10], to: [0.0, 0.09, 0.10], radius: 0.10 }
    joint: { x: [-0.7, 0.7], y: [-0.8, 0.8], z: [-0.7, 0.7], kp: 1000, kd: 100, torque_limit: 600 }
  - name: Neck
    parent: Chest
    offset: [0.0, 0.0, 0.22]
    mass: 1.0
    shapes:
      - capsule: { from: [0.0, 0.0, 0.01], to: [0.0, 0.0, 0.07], radius: 0.045 }
    joint: { x: [-1.0, 1.0], y: [-1.0, 1.0], z: [-1.2, 1.2], kp: 500, kd: 50, torque_limit: 200 }
  - name: Head
    parent: Neck
    offset: [0.0, 0.0, 0.09]
    mass: 3.9
    shapes:
      - sphere: { center: [0.01, 0.0, 0.06], radius: 0.095 }
    joint: { x: [-1.0, 1.0], y: [-1.0, 1.0], z: [-1.2, 1.2], kp: 500, kd: 50, torque_limit: 200 }

  - name: L_Thorax
    parent: Chest
    offset: [0.0, 0.07, 0.12]
    mass: 1.6
    shapes:
      - capsule: { from: [0.0, 0.02, 0.0], to: [0.0, 0.09, 0.0], radius: 0.045 }
    joint: { x: [-0.8, 0.8], y: [-0.8, 0.8], z: [-0.8, 0.8], kp: 500, kd: 50, torque_limit: 300 }
  - name: L_Shoulder
    parent: L_Thorax
    offset: [0.0, 0.11, 0.02]
    mass: 1.9
    shapes:
      - capsule: { from: [0.0, 0.03, 0.0], to: [0.0, 0.25, 0.0], radius: 0.045 }
    joint: { x: [-3.0, 3.0], y: [-3.0, 3.0], z: [-3.0, 3.0], kp: 500, kd: 50, torque_limit: 300 }
  - name: L_Elbow
    parent: L_Shoulder
    offset: [0.0, 0.29, 0.0]
    mass: 1.13
    shapes:
      - capsule: { from: [0.0, 0.03, 0.0], to: [0.0, 0.21, 0.0], radius: 0.038 }
    joint: { x: [-0.5, 0.5], y: [-2.0, 2.0], z: [-2.8, 0.1], kp: 500, kd: 50, torque_limit: 200 }
  - name: L_Wrist
    parent: L_Elbow
    offset: [0.0, 0.25, 0.0]
    mass: 0.25
    shapes:
      - capsule: { from: [0.0, 0.01, 0.0], to: [0.0, 0.06, 0.0], radius: 0.03 }
    joint: { x: [-1.3, 1.3], y: [-1.3, 1.3], z: [-1.3, 1.3], kp: 300, kd: 30, torque_limit: 100 }
  - name: L_Hand
    parent: L_Wrist
    offset: [0.0, 0.08, 0.0]
    mass: 0.18
    shapes:
      - capsule: { from: [0.0, 0.01, 0.0], to: [0.0, 0.06, 0.0], radius: 0.022 }
    joint: { x: [-1.0, 1.0], y: [-1.0, 1.0], z: [-1.0, 1.0], kp: 300, kd: 30, torque_limit: 100 }

  - name: R_Thorax
    parent: Chest
    offset: [0.0, -0.07, 0.12]
    mass: 1.6
    shapes:
      - capsule: { from: [0.0, -0.02, 0.0], to: [0.0, -0.09, 0.0], radius: 0.045 }
    joint: { x: [-0.8, 0.8], y: [-0.8, 0.8], z: [-0.8, 0.8], kp: 500, kd: 50, torque_limit: 300 }
  - name: R_Shoulder
    parent: R_Thorax
    offset: [0.0, -0.11, 0.02]
    mass: 1.9
    shapes:
      - capsule: { from: [0.0, -0.03, 0.0], to: [0.0, -0.25, 0.0], radius: 0.045 }
    joint: { x: [-3.0, 3.0], y: [-3.0, 3.0], z: [-3.0, 3.0], kp: 500, kd: 50, torque_limit: 300 }
  - name: R_Elbow
    parent: R_Shoulder
    offset: [0.0, -0.29, 0.0]
    mass: 1.13
    shapes:
      - capsule: { from: [0.0, -0.03, 0.0], to: [0.0, -0.21, 0.0], radius: 0.038 }
    joint: { x: [-0.5, 0.5], y: [-2.0, 2.0], z: [-0.1, 2.8], kp: 500, kd: 50, torque_limit: 200 }
  - name: R_Wrist
    parent: R_Elbow
    offset: [0.0, -0.25, 0.0]
    mass: 0.25
    shapes:
      - capsule: { from: [0.0, -0.01, 0.0], to: [0.0, -0.06, 0.0], radius: 0.03 }
    joint: { x: [-1.3, 1.3], y: [-1.3, 1.3], z: [-1.3, 1.3], kp: 300, kd: 30, torque_limit: 100 }
  - name: R_Hand
    parent: R_Wrist
    offset: [0.0, -0.08, 0.0]
    mass: 0.18
    shapes:
      - capsule: { from: [0.0, -0.01, 0.0], to: [0.0, -0.06, 0.0], radius: 0.022 }
    joint: { x: [-1.0, 1.0], y: [-1.0, 1.0], z: [-1.0, 1.0], kp: 300, kd: 30, torque_limit: 100 }
