train:
  seed: 1
  ppo:
    gamma: 0.99
    gae_lambda: 0.95
    clip: 0.2
    learning_rate: 0.0001
    desired_kl: 0.008
    critic_learning_rate: 0.0001
    epochs: 4
    minibatch_size: 1024
    horizon: 32
    value_clip: 1.0
    value_coef: 1.0
    entropy_coef: 0.0
    max_grad_norm: 1.0
    adam_beta1: 0.9
    adam_beta2: 0.999
    adam_eps: 1e-8
    total_samples: 8000000
    critic_warmup_updates: 0
  checkpoint:
    every_updates: 25
    keep: 2
  task:
    sampling: duration
    temperature: 0.1
    worlds: 64
    reward:
      w_pos: 0.4
      k_pos: 100.0
      w_rot: 0.25
      k_rot: 10.0
      w_vel: 0.1
      k_vel: 0.1
      w_angvel: 0.1
      k_angvel: 0.1
      w_joint_pos: 0.1
      k_joint_pos: 5.0
      w_joint_vel: 0.05
      k_joint_vel: 0.05
      energy_coef: 0.0001
      energy_weight: 0.5
    termination_distance: 0.5
    termination_any_body_m: 0.25
    failure_start_share: 0.5
    failure_start_lead_s: 0.5
    episode_steps: 300
    bootstrap_clip_end: false
    residual_action: true
    action_scale: 1.0
    partner_obs: true
    obs_noise: 0.0
    throw_masses: []
    throw_interval_s: 1.0
    throw_speed: 5.0
sim:
  control_hz: 30.0
  physics_hz: 60.0
  substeps: 4
  pgs_iterations: 8
  stabilization_iterations: 1
  armature:
    L_Elbow: 0.02
    L_Hand: 0.02
    L_Shoulder: 0.02
    L_Wrist: 0.02
    R_Elbow: 0.02
    R_Hand: 0.02
    R_Shoulder: 0.02
    R_Wrist: 0.02
  armature_default: 0.1
  friction: 1.0
  self_collision: false
  gravity: 9.81
manifest: data/manifest.yaml
split: train
clips:
- cmu_20_13_21_13_blind_mans_bluff
init_policy: policies/mlp-six-pairs
