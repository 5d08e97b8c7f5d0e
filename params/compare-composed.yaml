# The plan behind experiments/compare (2026-12-12 to 12-16): the paper's experiments at 2M samples on
# the real hand-shake and composed pairs. Kept so that page rebuilds (`duet-train compare --plan
# params/compare-composed.yaml --out experiments/compare --tables-only`). Since 2026-12-17 the composed
# punch and standing kick are placed further apart (the old placements interpenetrated, docs/motion.md),
# so a rerun would train on other clips; the current plan is params/compare.yaml, on real pairs.
config: params/train-mean-termination.yaml  # what its runs trained with: the mean termination rule alone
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
