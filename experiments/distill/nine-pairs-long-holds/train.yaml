# Training configuration (duet::train_config::TrainConfig). Mirrors the defaults in src/train_config.rs;
# each field's reason is documented there. Unknown keys and out-of-range values are refused by name.
seed: 2

ppo:
  gamma: 0.99            # PHC
  gae_lambda: 0.95       # PHC
  clip: 0.2              # PHC
  learning_rate: 1.0e-4  # initial; PHC 2e-5 at ~98k samples per update; ours are smaller
  desired_kl: 0.008      # KL-adaptive step size (rl_games); 0 = fixed learning_rate
  critic_learning_rate: 1.0e-4  # fixed; 0 = follow the actor's adaptive step size
  epochs: 4              # PHC 6
  minibatch_size: 1024   # 4 steps per epoch; faster per sample than 4096 here (docs/learning.md)
  horizon: 32            # control steps per row per rollout, PHC 32
  value_clip: 1.0        # clipped value loss, return units (rl_games/PHC clip values too); 0 = off
  value_coef: 1.0
  entropy_coef: 0.0      # PHC
  max_grad_norm: 1.0
  adam_beta1: 0.9
  adam_beta2: 0.999
  adam_eps: 1.0e-8
  total_samples: 10000000
  critic_warmup_updates: 0  # train --init-policy: critic-only updates first (untrained critic); 0 = off

network:
  arch: mlp              # mlp | moe | pnn | progressive
  hidden: [256, 256]     # sized for 2 CPU cores, docs/learning.md
  critic_hidden: [256, 256]
  leaky_slope: 0.01
  init_log_std: -2.3     # sigma 0.1 rad (PHC fixes 0.055)
  obs_clip: 5.0
  actor_out_scale: 0.01

moe:
  experts: 4
  gate_hidden: [128, 128]

pnn:
  columns: 4
  composer: true             # PHC's composer over the frozen columns (the paper's PNN gating network)
  composer_share: 0.2        # of ppo.total_samples; the columns split the rest
  composer_hidden: [128, 128]

progressive:
  max_experts: 4             # paper
  ratio_rule: min            # min (docs/design.md section 6) | paper_max (the paper's printed equation)
  progressive_sampling: true
  adapters: true
  adapter_loss_weight: 0.03  # paper
  gating_hidden: [128, 128]
  gating_learning_rate: 3.0e-4
  stagnation_window: 200     # PPO updates (819,200 samples at 4,096 per update); 25 froze expert 1 at 205k samples, docs/learning.md
  stagnation_threshold: 0.005

checkpoint:
  every_updates: 25
  keep: 2

task:                      # src/task/config.rs documents each field and its source
  sampling: uniform          # each clip equally often: the ten 10-s holds would take 80 % of the starts by duration
  temperature: 0.1           # softmax strategy only
  worlds: 64                 # 128 rows x horizon 32 = 4096 samples per update
  reward:
    w_pos: 0.4               # PHC 0.5
    k_pos: 100.0             # PHC
    w_rot: 0.25              # PHC 0.3
    k_rot: 10.0              # PHC
    w_vel: 0.1               # PHC
    k_vel: 0.1               # PHC
    w_angvel: 0.1            # PHC
    k_angvel: 0.1            # PHC
    w_joint_pos: 0.1         # ours (the paper's term; weights in its unpublished supplement)
    k_joint_pos: 5.0         # ours
    w_joint_vel: 0.05        # ours
    k_joint_vel: 0.05        # ours
    energy_coef: 0.0001      # per W; PHC 5e-4, ProtoMotions 1e-5 (src/task/config.rs)
    energy_weight: 0.5       # paper
  termination_distance: 0.5  # m, mean body distance (docs/design.md section 5)
  termination_any_body_m: 0.25 # training only: also end when any body is this far, m (PHC's; the lever of docs/learning.md); 0 = off
  failure_start_share: 0.0     # training only: share of starts drawn where episodes failed; 0 = off
  failure_start_lead_s: 0.5    # such a start is this long before the recorded failure, s
  episode_steps: 300         # PHC: 10 s
  bootstrap_clip_end: false  # clip end = end of the task (value 0); true: a bootstrapped time-out
  residual_action: true
  action_scale: 1.0
  partner_obs: true
  obs_noise: 0.0            # robustness runs: Gaussian noise scale on observations
  throw_masses: []           # robustness runs: kg, e.g. [3, 7, 15] (the paper's)
  throw_interval_s: 1.0      # mean time between throws per world
  throw_speed: 5.0           # m/s
