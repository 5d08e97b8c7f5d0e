config: params/train.yaml
data: data/manifest.yaml
train_clips:
- cmu_18_01_19_01_handshake
- cmu_18_04_19_04_pull
- cmu_18_07_19_07_lead
- cmu_20_02_21_02_link_arms
- cmu_20_11_21_11_high_five
- cmu_22_12_23_12_stumble
test_clips:
- cmu_18_02_19_02_handshake
- cmu_20_03_21_03_link_arms
samples: 5120000
seeds:
- 1
- 2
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
