# The tracking comparison (Table 1) on every kind of clip in our data set: the interactions of
# params/compare.yaml plus real single-character clips, at the same budget. `duet-train compare
# --plan params/compare-singles.yaml --out experiments/compare-singles`; see docs/compare.md.
config: params/train-mean-termination.yaml  # what its runs trained with: the mean termination rule alone
data: data/manifest.yaml
# Interactions (the real hand-shake pair, two composed pairs) and three single clips (a CMU walk, the
# DeepMimic walk and dance); held out: the composed kick against a wave, a DeepMimic dance and run.
train_clips: [cmu_18_01_19_01_handshake, composed_punch_vs_wave, composed_kick_vs_stand, cmu_16_11_walk, deepmimic_walk, deepmimic_dance_a]
test_clips: [composed_kick_vs_wave, deepmimic_dance_b, deepmimic_run]
samples: 2000000
studies: [tracking]
