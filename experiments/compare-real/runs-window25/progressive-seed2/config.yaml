seed: 2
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
  total_samples: 5120000
  critic_warmup_updates: 0
network:
  arch: progressive
  hidden:
  - 256
  - 256
  critic_hidden:
  - 256
  - 256
  leaky_slope: 0.01
  init_log_std: -2.3
  obs_clip: 5.0
  actor_out_scale: 0.01
moe:
  experts: 4
  gate_hidden:
  - 128
  - 128
pnn:
  columns: 4
  composer: true
  composer_share: 0.2
  composer_hidden:
  - 128
  - 128
progressive:
  max_experts: 4
  ratio_rule: min
  progressive_sampling: true
  adapters: true
  adapter_loss_weight: 0.03
  gating_hidden:
  - 128
  - 128
  gating_learning_rate: 0.0003
  stagnation_window: 25
  stagnation_threshold: 0.005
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
  failure_start_share: 0.0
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
