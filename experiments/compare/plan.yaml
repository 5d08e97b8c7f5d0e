config: params/train-mean-termination.yaml
data: data/manifest.yaml
train_clips:
- cmu_18_01_19_01_handshake
- composed_punch_vs_wave
- composed_kick_vs_stand
test_clips:
- composed_kick_vs_wave
samples: 2000000
studies:
- tracking
- experts
- robustness
- ablation
- sampling
robustness:
  retrain: true
  throw_masses:
  - 3.0
  - 7.0
  - 15.0
  obs_noise:
  - 0.1
  - 0.3
  - 0.7
  train_obs_noise: 0.3
