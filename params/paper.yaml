# The paper's own figures (InterHuman, ~70 h on an A100), shown beside ours in `duet-train compare`'s
# results.md. Success in %, MPJPE in mm, times in hours; one row per architecture or variant.
# Table 1, tracking: train success, train MPJPE, test success, test MPJPE.
tracking:
- [mlp, [53.3, 81.3, 28.5, 117.0]]
- [moe, [76.2, 55.7, 64.0, 69.4]]
- [pnn, [82.3, 50.9, 78.7, 58.1]]
- [progressive, [91.8, 37.9, 85.2, 43.4]]
# Table 3, robustness: objects thrown (success, MPJPE), observation noise (success, MPJPE).
robustness:
- [mlp, [14.5, 177.6, 20.3, 139.9]]
- [moe, [52.4, 90.6, 57.1, 81.1]]
- [pnn, [55.3, 84.3, 59.5, 77.0]]
- [progressive, [75.3, 59.0, 80.2, 52.9]]
# Table 4, expert contribution: experts 1..5 (success, MPJPE, training hours).
experts:
- [61.1, 83.4, 29.0]
- [72.6, 60.2, 19.0]
- [82.7, 47.5, 15.0]
- [85.2, 43.4, 7.0]
- [85.8, 42.7, 2.0]
# Table 5, ablation: full, w/o PSS, w/o adapters, w/o adapter loss (success, MPJPE, training hours).
ablation:
- [85.2, 43.4, 70.0]
- [68.0, 64.1, 167.0]
- [76.3, 60.9, 122.0]
- [82.3, 49.1, 70.0]
# Table 6, motion sampling: uniform, duration, success rate, tracking reward (success, episode s).
sampling:
- [74.4, 14.9]
- [81.7, 17.1]
- [88.4, 20.5]
- [91.8, 21.2]
