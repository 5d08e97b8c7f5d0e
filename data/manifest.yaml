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
  - hands
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 76
  duration_s: 2.5
  synthetic: false
  source: 18_01.bvh + 19_01.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_18_02_19_02_handshake
  path: cmu_18_02_19_02_handshake.safetensors
  split: test
  tags:
  - interaction
  - real
  - cmu
  - handshake
  - hands
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 76
  duration_s: 2.5
  synthetic: false
  source: 18_02.bvh + 19_02.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_18_04_19_04_pull
  path: cmu_18_04_19_04_pull.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - pull
  - hands
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 102
  duration_s: 3.367
  synthetic: false
  source: 18_04.bvh + 19_04.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_18_05_19_05_pull_elbow
  path: cmu_18_05_19_05_pull_elbow.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - pull
  - arm
  contact_kinds:
  - hands
  - arm
  penetration_max_mm: 37.3
  contact_frames: 43-45, 47-50
  contact_share: 0.064
  characters: 2
  frames: 110
  duration_s: 3.633
  synthetic: false
  source: 18_05.bvh + 19_05.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_18_07_19_07_lead
  path: cmu_18_07_19_07_lead.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - lead
  - arm
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 73
  duration_s: 2.4
  synthetic: false
  source: 18_07.bvh + 19_07.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_20_02_21_02_link_arms
  path: cmu_20_02_21_02_link_arms.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - link_arms
  - arm
  contact_kinds:
  - hands
  - arm
  penetration_max_mm: 60.6
  contact_frames: 0-57
  contact_share: 1.0
  characters: 2
  frames: 58
  duration_s: 1.9
  synthetic: false
  source: 20_02.bvh + 21_02.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_20_03_21_03_link_arms
  path: cmu_20_03_21_03_link_arms.safetensors
  split: test
  tags:
  - interaction
  - real
  - cmu
  - link_arms
  - arm
  contact_kinds:
  - hands
  - arm
  penetration_max_mm: 32.2
  contact_frames: 0-68
  contact_share: 1.0
  characters: 2
  frames: 69
  duration_s: 2.267
  synthetic: false
  source: 20_03.bvh + 21_03.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_20_09_21_09_ring_around
  path: cmu_20_09_21_09_ring_around.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - ring_around
  - hands
  contact_kinds:
  - hands
  - arm
  penetration_max_mm: 64.5
  contact_frames: 17-74, 98-99, 101-144, 148-158
  contact_share: 0.706
  characters: 2
  frames: 163
  duration_s: 5.4
  synthetic: false
  source: 20_09.bvh + 21_09.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_20_11_21_11_high_five
  path: cmu_20_11_21_11_high_five.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - high_five
  - hands
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 58
  duration_s: 1.9
  synthetic: false
  source: 20_11.bvh + 21_11.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_22_12_23_12_stumble
  path: cmu_22_12_23_12_stumble.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - stumble
  - body
  contact_kinds:
  - hands
  - arm
  - body
  penetration_max_mm: 26.5
  contact_frames: 0-18
  contact_share: 0.25
  characters: 2
  frames: 76
  duration_s: 2.5
  synthetic: false
  source: 22_12.bvh + 23_12.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_20_13_21_13_blind_mans_bluff
  path: cmu_20_13_21_13_blind_mans_bluff.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - tag_game
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 405
  duration_s: 13.467
  synthetic: false
  source: 20_13.bvh + 21_13.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_22_13_23_13_pass_soda
  path: cmu_22_13_23_13_pass_soda.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - pass_object
  - hands
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 230
  duration_s: 7.633
  synthetic: false
  source: 22_13.bvh + 23_13.bvh
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: cmu_22_08_23_08_hold_hands
  path: cmu_22_08_23_08_hold_hands.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - hold_hands
  - hands
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 57
  duration_s: 1.867
  synthetic: false
  source: 22_08.bvh + 23_08.bvh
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
  split: train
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
  split: train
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
  split: train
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
  split: train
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
  split: train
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
  - body
  contact_kinds:
  - hands
  - arm
  penetration_max_mm: 56.7
  contact_frames: 28-46
  contact_share: 0.297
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
  - body
  contact_kinds:
  - body
  penetration_max_mm: 48.8
  contact_frames: '24'
  contact_share: 0.022
  characters: 2
  frames: 46
  duration_s: 1.5
  synthetic: true
  source: 'composed: a = humanoid3d_kick.txt from 0.00 s, b = humanoid3d_walk.txt from 0.00 s (held)'
  licence: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap
- name: composed_kick_vs_wave
  path: composed_kick_vs_wave.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - strike
  - body
  contact_kinds:
  - body
  penetration_max_mm: 53.4
  contact_frames: '19'
  contact_share: 0.022
  characters: 2
  frames: 46
  duration_s: 1.5
  synthetic: true
  source: 'composed: a = humanoid3d_kick.txt from 0.00 s, b = 141_16.bvh from 0.00 s'
  licence: 'a: MIT (xbpeng/DeepMimic, Copyright (c) 2018 Xue Bin Peng); clips attributed to CMU/SFU mocap; b: CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu); BVH re-written by amireskandariii/motionedit (no licence file of its own)'
