# The paper's experiments (section 4) on the real CMU two-person pairs, at one equal budget:
# `duet-train compare --out experiments/compare-real`. Each run trains from `config` with `samples`
# samples; see docs/compare.md. The split is the manifest's (data/manifest.yaml, docs/motion.md): six
# pairs to train on, the second takes of the hand-shake and of linking arms held out.
config: params/train.yaml
data: data/manifest.yaml
train_clips: [cmu_18_01_19_01_handshake, cmu_18_04_19_04_pull, cmu_18_07_19_07_lead, cmu_20_02_21_02_link_arms, cmu_20_11_21_11_high_five, cmu_22_12_23_12_stumble]
test_clips: [cmu_18_02_19_02_handshake, cmu_20_03_21_03_link_arms]
# The budget where the first method reached 90 % training success (the tracking issue's rule, at most
# 30M): PPO alone with the any-body termination, one MLP on these six pairs, at 5.12M samples (update
# 1250 of experiments/levers/termination-any-body; docs/learning.md).
samples: 5120000
# Two seeds per cell; `--seeds 1` and `--seeds 2` run them as two processes.
seeds: [1, 2]
studies: [tracking, experts, robustness, ablation, sampling]
robustness:
  retrain: true              # the paper retrains every model with the perturbation
  throw_masses: [3, 7, 15]   # kg, the paper's
  obs_noise: [0.1, 0.3, 0.7] # the paper's scales
  train_obs_noise: 0.3
