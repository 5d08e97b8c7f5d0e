# Training configuration (duet::train_config::TrainConfig). Mirrors the defaults in src/train_config.rs;
# each field's reason is documented there. Unknown keys and out-of-range values are refused by name.
seed: 1

ppo:
  gamma: 0.99            # PHC
  gae_lambda: 0.95       # PHC
  clip: 0.2              # PHC
  learning_rate: 1.0e-4  # PHC 2e-5 at ~98k samples per update; ours are smaller
  epochs: 5              # PHC 6
  minibatch_size: 4096   # candle CPU throughput knee (docs/learning.md)
  horizon: 32            # control steps per row per rollout, PHC 32
  value_coef: 1.0
  entropy_coef: 0.0      # PHC
  max_grad_norm: 1.0
  adam_beta1: 0.9
  adam_beta2: 0.999
  adam_eps: 1.0e-8
  total_samples: 10000000

network:
  arch: mlp              # mlp | moe | pnn | progressive
  hidden: [256, 256]     # sized for 2 CPU cores, docs/learning.md
  critic_hidden: [256, 256]
  leaky_slope: 0.01
  init_log_std: -1.6     # sigma 0.2 rad
  obs_clip: 5.0
  actor_out_scale: 0.01

moe:
  experts: 4
  gate_hidden: [128, 128]

pnn:
  columns: 4

progressive:
  max_experts: 4             # paper
  ratio_rule: min            # min (DESIGN section 6) | paper_max (the paper's printed equation)
  progressive_sampling: true
  adapters: true
  adapter_loss_weight: 0.03  # paper
  gating_hidden: [128, 128]
  gating_learning_rate: 3.0e-4
  stagnation_window: 25      # PPO updates
  stagnation_threshold: 0.005

checkpoint:
  every_updates: 25
  keep: 2

# task: the tracking task's section (observation, reward terms, episodes) is added with the task code.
