# The paper's experiments (section 4) at one equal budget: `duet-train compare --out DIR`.
# Each run trains from `config` with `samples` samples; see docs/compare.md.
config: params/train.yaml
data: data/manifest.yaml
# The interactions: the real hand-shake pair and two composed pairs; the held-out composed pair is the test set.
train_clips: [cmu_18_01_19_01_handshake, composed_punch_vs_wave, composed_kick_vs_stand]
test_clips: [composed_kick_vs_wave]
samples: 2000000
studies: [tracking, experts, robustness, ablation, sampling]
robustness:
  retrain: true              # the paper retrains every model with the perturbation
  throw_masses: [3, 7, 15]   # kg, the paper's
  obs_noise: [0.1, 0.3, 0.7] # the paper's scales
  train_obs_noise: 0.3
