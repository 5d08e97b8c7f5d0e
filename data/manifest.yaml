# duet motion data set (written by `duet-train data rebuild`; see docs/motion.md).
clips:
- name: cmu_18_01_19_01_handshake
  path: cmu_18_01_19_01_handshake.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - handshake
  characters: 2
  frames: 76
  duration_s: 2.5
  synthetic: false
  source: 18_01.bvh + 19_01.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_16_11_walk
  path: cmu_16_11_walk.safetensors
  split: train
  tags:
  - single
  - real
  - cmu
  - walk
  characters: 1
  frames: 134
  duration_s: 4.433
  synthetic: false
  source: 16_11.bvh
  licence: CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu); BVH re-written by amireskandariii/motionedit (no licence file of its own)
- name: cmu_01_01_jumps
  path: cmu_01_01_jumps.safetensors
  split: train
  tags:
  - single
  - real
  - cmu
  - jump
  characters: 1
  frames: 688
  duration_s: 22.9
  synthetic: false
  source: 01_01.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_131_01_walk
  path: cmu_131_01_walk.safetensors
  split: train
  tags:
  - single
  - real
  - cmu
  - walk
  characters: 1
  frames: 249
  duration_s: 8.267
  synthetic: false
  source: 131_01.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_131_02_walk
  path: cmu_131_02_walk.safetensors
  split: train
  tags:
  - single
  - real
  - cmu
  - walk
  characters: 1
  frames: 312
  duration_s: 10.367
  synthetic: false
  source: 131_02.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_131_03_hop
  path: cmu_131_03_hop.safetensors
  split: test
  tags:
  - single
  - real
  - cmu
  - hop
  characters: 1
  frames: 276
  duration_s: 9.167
  synthetic: false
  source: 131_03.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_141_16_wave
  path: cmu_141_16_wave.safetensors
  split: test
  tags:
  - single
  - real
  - cmu
  - wave
  characters: 1
  frames: 75
  duration_s: 2.467
  synthetic: false
  source: 141_16.bvh
  licence: CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu); BVH re-written by amireskandariii/motionedit (no licence file of its own)
- name: deepmimic_walk
  path: deepmimic_walk.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - walk
  characters: 1
  frames: 38
  duration_s: 1.233
  synthetic: false
  source: humanoid3d_walk.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_run
  path: deepmimic_run.safetensors
  split: test
  tags:
  - single
  - real
  - deepmimic
  - run
  characters: 1
  frames: 24
  duration_s: 0.767
  synthetic: false
  source: humanoid3d_run.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_jump
  path: deepmimic_jump.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - jump
  characters: 1
  frames: 53
  duration_s: 1.733
  synthetic: false
  source: humanoid3d_jump.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_punch
  path: deepmimic_punch.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - strike
  characters: 1
  frames: 64
  duration_s: 2.1
  synthetic: false
  source: humanoid3d_punch.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_kick
  path: deepmimic_kick.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - strike
  characters: 1
  frames: 46
  duration_s: 1.5
  synthetic: false
  source: humanoid3d_kick.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_spinkick
  path: deepmimic_spinkick.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - strike
  characters: 1
  frames: 39
  duration_s: 1.267
  synthetic: false
  source: humanoid3d_spinkick.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_dance_a
  path: deepmimic_dance_a.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - dance
  characters: 1
  frames: 49
  duration_s: 1.6
  synthetic: false
  source: humanoid3d_dance_a.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_dance_b
  path: deepmimic_dance_b.safetensors
  split: test
  tags:
  - single
  - real
  - deepmimic
  - dance
  characters: 1
  frames: 76
  duration_s: 2.5
  synthetic: false
  source: humanoid3d_dance_b.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_spin
  path: deepmimic_spin.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - turn
  characters: 1
  frames: 133
  duration_s: 4.4
  synthetic: false
  source: humanoid3d_spin.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_backflip
  path: deepmimic_backflip.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - acrobatic
  characters: 1
  frames: 53
  duration_s: 1.733
  synthetic: false
  source: humanoid3d_backflip.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_cartwheel
  path: deepmimic_cartwheel.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - acrobatic
  characters: 1
  frames: 82
  duration_s: 2.7
  synthetic: false
  source: humanoid3d_cartwheel.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_roll
  path: deepmimic_roll.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - acrobatic
  characters: 1
  frames: 61
  duration_s: 2.0
  synthetic: false
  source: humanoid3d_roll.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_crawl
  path: deepmimic_crawl.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - crawl
  characters: 1
  frames: 88
  duration_s: 2.9
  synthetic: false
  source: humanoid3d_crawl.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_getup_facedown
  path: deepmimic_getup_facedown.safetensors
  split: train
  tags:
  - single
  - real
  - deepmimic
  - getup
  characters: 1
  frames: 91
  duration_s: 3.0
  synthetic: false
  source: humanoid3d_getup_facedown.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: deepmimic_getup_faceup
  path: deepmimic_getup_faceup.safetensors
  split: test
  tags:
  - single
  - real
  - deepmimic
  - getup
  characters: 1
  frames: 113
  duration_s: 3.733
  synthetic: false
  source: humanoid3d_getup_faceup.txt
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: composed_punch_vs_wave
  path: composed_punch_vs_wave.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - strike
  characters: 2
  frames: 64
  duration_s: 2.1
  synthetic: true
  source: 'composed: a = humanoid3d_punch.txt from 0.00 s, b = 141_16.bvh from 0.00 s'
  licence: 'a: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap; b: CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu); BVH re-written by amireskandariii/motionedit (no licence file of its own)'
- name: composed_kick_vs_stand
  path: composed_kick_vs_stand.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - strike
  characters: 2
  frames: 46
  duration_s: 1.5
  synthetic: true
  source: 'composed: a = humanoid3d_kick.txt from 0.00 s, b = humanoid3d_walk.txt from 0.00 s (held)'
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: composed_kick_vs_wave
  path: composed_kick_vs_wave.safetensors
  split: test
  tags:
  - interaction
  - synthetic
  - strike
  characters: 2
  frames: 46
  duration_s: 1.5
  synthetic: true
  source: 'composed: a = humanoid3d_kick.txt from 0.00 s, b = 141_16.bvh from 0.00 s'
  licence: 'a: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap; b: CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu); BVH re-written by amireskandariii/motionedit (no licence file of its own)'
