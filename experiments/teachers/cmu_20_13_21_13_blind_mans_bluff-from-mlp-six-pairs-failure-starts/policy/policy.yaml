obs_dim: 784
act_dim: 69
network:
  arch: mlp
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
  stagnation_window: 200
  stagnation_threshold: 0.005
expert_slots: 1
experts_in_use: 1
humanoid_hash: e3085632d1c83e47
obs_layout_hash: 850323178b5e5abb
composing: false
