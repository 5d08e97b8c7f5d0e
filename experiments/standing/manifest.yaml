# the standing experiment's data: real training clips, held frames and rest-pose pairs (make_held.py)
clips:
- name: cmu_18_01_19_01_handshake
  path: ../../data/cmu_18_01_19_01_handshake.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - handshake
  - hands
  contact_kinds: &id001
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
- name: cmu_18_04_19_04_pull
  path: ../../data/cmu_18_04_19_04_pull.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - pull
  - hands
  contact_kinds: &id002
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
- name: cmu_18_07_19_07_lead
  path: ../../data/cmu_18_07_19_07_lead.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - lead
  - arm
  contact_kinds: &id003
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
  path: ../../data/cmu_20_02_21_02_link_arms.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - link_arms
  - arm
  contact_kinds: &id004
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
- name: cmu_20_11_21_11_high_five
  path: ../../data/cmu_20_11_21_11_high_five.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - high_five
  - hands
  contact_kinds: &id005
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
  path: ../../data/cmu_22_12_23_12_stumble.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - stumble
  - body
  contact_kinds: &id006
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
- name: cmu_18_05_19_05_pull_elbow
  path: ../../data/cmu_18_05_19_05_pull_elbow.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - pull
  - arm
  contact_kinds: &id007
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
- name: cmu_20_09_21_09_ring_around
  path: ../../data/cmu_20_09_21_09_ring_around.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - ring_around
  - hands
  contact_kinds: &id008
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
- name: cmu_22_08_23_08_hold_hands
  path: ../../data/cmu_22_08_23_08_hold_hands.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - hold_hands
  - hands
  contact_kinds: &id009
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
- name: cmu_22_13_23_13_pass_soda
  path: ../../data/cmu_22_13_23_13_pass_soda.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - pass_object
  - hands
  contact_kinds: &id010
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
- name: cmu_20_13_21_13_blind_mans_bluff
  path: ../../data/cmu_20_13_21_13_blind_mans_bluff.safetensors
  split: train
  tags:
  - interaction
  - real
  - cmu
  - tag_game
  contact_kinds: &id011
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
- name: cmu_141_16_wave
  path: ../../data/cmu_141_16_wave.safetensors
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
- name: held_first_cmu_18_01_19_01_handshake
  path: held_first_cmu_18_01_19_01_handshake.safetensors
  split: train
  tags: &id012
  - interaction
  - synthetic
  - held
  contact_kinds: *id001
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_01.bvh + 19_01.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_18_01_19_01_handshake
  path: held_middle_cmu_18_01_19_01_handshake.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id001
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_01.bvh + 19_01.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_18_01_19_01_handshake
  path: held_last_cmu_18_01_19_01_handshake.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id001
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_01.bvh + 19_01.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_18_04_19_04_pull
  path: held_first_cmu_18_04_19_04_pull.safetensors
  split: train
  tags: &id013
  - interaction
  - synthetic
  - held
  contact_kinds: *id002
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_04.bvh + 19_04.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_18_04_19_04_pull
  path: held_middle_cmu_18_04_19_04_pull.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id002
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_04.bvh + 19_04.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_18_04_19_04_pull
  path: held_last_cmu_18_04_19_04_pull.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id002
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_04.bvh + 19_04.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_18_07_19_07_lead
  path: held_first_cmu_18_07_19_07_lead.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id003
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_07.bvh + 19_07.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_18_07_19_07_lead
  path: held_middle_cmu_18_07_19_07_lead.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id003
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_07.bvh + 19_07.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_18_07_19_07_lead
  path: held_last_cmu_18_07_19_07_lead.safetensors
  split: train
  tags: &id014
  - interaction
  - synthetic
  - held
  contact_kinds: *id003
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_07.bvh + 19_07.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_20_02_21_02_link_arms
  path: held_first_cmu_20_02_21_02_link_arms.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id004
  penetration_max_mm: 60.6
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_02.bvh + 21_02.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_20_02_21_02_link_arms
  path: held_middle_cmu_20_02_21_02_link_arms.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id004
  penetration_max_mm: 60.6
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_02.bvh + 21_02.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_20_02_21_02_link_arms
  path: held_last_cmu_20_02_21_02_link_arms.safetensors
  split: train
  tags: &id015
  - interaction
  - synthetic
  - held
  contact_kinds: *id004
  penetration_max_mm: 60.6
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_02.bvh + 21_02.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_20_11_21_11_high_five
  path: held_first_cmu_20_11_21_11_high_five.safetensors
  split: train
  tags: &id016
  - interaction
  - synthetic
  - held
  contact_kinds: *id005
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_11.bvh + 21_11.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_20_11_21_11_high_five
  path: held_middle_cmu_20_11_21_11_high_five.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id005
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_11.bvh + 21_11.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_20_11_21_11_high_five
  path: held_last_cmu_20_11_21_11_high_five.safetensors
  split: train
  tags: &id017
  - interaction
  - synthetic
  - held
  contact_kinds: *id005
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_11.bvh + 21_11.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_22_12_23_12_stumble
  path: held_first_cmu_22_12_23_12_stumble.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id006
  penetration_max_mm: 26.5
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_12.bvh + 23_12.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_22_12_23_12_stumble
  path: held_middle_cmu_22_12_23_12_stumble.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id006
  penetration_max_mm: 26.5
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_12.bvh + 23_12.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_22_12_23_12_stumble
  path: held_last_cmu_22_12_23_12_stumble.safetensors
  split: train
  tags: &id018
  - interaction
  - synthetic
  - held
  contact_kinds: *id006
  penetration_max_mm: 26.5
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_12.bvh + 23_12.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_18_05_19_05_pull_elbow
  path: held_first_cmu_18_05_19_05_pull_elbow.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id007
  penetration_max_mm: 37.3
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_05.bvh + 19_05.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_18_05_19_05_pull_elbow
  path: held_middle_cmu_18_05_19_05_pull_elbow.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id007
  penetration_max_mm: 37.3
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_05.bvh + 19_05.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_18_05_19_05_pull_elbow
  path: held_last_cmu_18_05_19_05_pull_elbow.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id007
  penetration_max_mm: 37.3
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 18_05.bvh + 19_05.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_20_09_21_09_ring_around
  path: held_first_cmu_20_09_21_09_ring_around.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id008
  penetration_max_mm: 64.5
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_09.bvh + 21_09.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_20_09_21_09_ring_around
  path: held_middle_cmu_20_09_21_09_ring_around.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id008
  penetration_max_mm: 64.5
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_09.bvh + 21_09.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_20_09_21_09_ring_around
  path: held_last_cmu_20_09_21_09_ring_around.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id008
  penetration_max_mm: 64.5
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_09.bvh + 21_09.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_22_08_23_08_hold_hands
  path: held_first_cmu_22_08_23_08_hold_hands.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id009
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_08.bvh + 23_08.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_22_08_23_08_hold_hands
  path: held_middle_cmu_22_08_23_08_hold_hands.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id009
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_08.bvh + 23_08.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_22_08_23_08_hold_hands
  path: held_last_cmu_22_08_23_08_hold_hands.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id009
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_08.bvh + 23_08.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_22_13_23_13_pass_soda
  path: held_first_cmu_22_13_23_13_pass_soda.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id010
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_13.bvh + 23_13.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_22_13_23_13_pass_soda
  path: held_middle_cmu_22_13_23_13_pass_soda.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id010
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_13.bvh + 23_13.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_22_13_23_13_pass_soda
  path: held_last_cmu_22_13_23_13_pass_soda.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id010
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 22_13.bvh + 23_13.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_first_cmu_20_13_21_13_blind_mans_bluff
  path: held_first_cmu_20_13_21_13_blind_mans_bluff.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id011
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_13.bvh + 21_13.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_middle_cmu_20_13_21_13_blind_mans_bluff
  path: held_middle_cmu_20_13_21_13_blind_mans_bluff.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id011
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_13.bvh + 21_13.bvh (middle frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: held_last_cmu_20_13_21_13_blind_mans_bluff
  path: held_last_cmu_20_13_21_13_blind_mans_bluff.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds: *id011
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 20_13.bvh + 21_13.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: rest_pose_pair_80cm
  path: rest_pose_pair_80cm.safetensors
  split: train
  tags: &id019
  - interaction
  - synthetic
  - held
  contact_kinds: &id020
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the humanoid''s rest pose'
  licence: generated by duet (no third-party data)
- name: rest_pose_pair_120cm
  path: rest_pose_pair_120cm.safetensors
  split: train
  tags: &id021
  - interaction
  - synthetic
  - held
  contact_kinds: &id022
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the humanoid''s rest pose'
  licence: generated by duet (no third-party data)
- name: rest_pose_pair_160cm
  path: rest_pose_pair_160cm.safetensors
  split: train
  tags: &id023
  - interaction
  - synthetic
  - held
  contact_kinds: &id024
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the humanoid''s rest pose'
  licence: generated by duet (no third-party data)
- name: raised_arm_pair_100cm
  path: raised_arm_pair_100cm.safetensors
  split: train
  tags: &id025
  - interaction
  - synthetic
  - held
  contact_kinds: &id026
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the pose of the node''s throw test (waving_pair(0.0))'
  licence: generated by duet (no third-party data)
- name: arm_pose_pair_0
  path: arm_pose_pair_0.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the rest pose with arm poses of real training frames'
  licence: generated by duet; arm rotations from CMU frames (CMU terms)
- name: arm_pose_pair_1
  path: arm_pose_pair_1.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the rest pose with arm poses of real training frames'
  licence: generated by duet; arm rotations from CMU frames (CMU terms)
- name: arm_pose_pair_2
  path: arm_pose_pair_2.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the rest pose with arm poses of real training frames'
  licence: generated by duet; arm rotations from CMU frames (CMU terms)
- name: arm_pose_pair_3
  path: arm_pose_pair_3.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the rest pose with arm poses of real training frames'
  licence: generated by duet; arm rotations from CMU frames (CMU terms)
- name: arm_pose_pair_4
  path: arm_pose_pair_4.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the rest pose with arm poses of real training frames'
  licence: generated by duet; arm rotations from CMU frames (CMU terms)
- name: arm_pose_pair_5
  path: arm_pose_pair_5.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the rest pose with arm poses of real training frames'
  licence: generated by duet; arm rotations from CMU frames (CMU terms)
- name: arm_pose_pair_6
  path: arm_pose_pair_6.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the rest pose with arm poses of real training frames'
  licence: generated by duet; arm rotations from CMU frames (CMU terms)
- name: arm_pose_pair_7
  path: arm_pose_pair_7.safetensors
  split: train
  tags:
  - interaction
  - synthetic
  - held
  contact_kinds:
  - none
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 91
  duration_s: 3.0
  synthetic: true
  source: 'generated: the rest pose with arm poses of real training frames'
  licence: generated by duet; arm rotations from CMU frames (CMU terms)
- name: long_held_first_cmu_18_01_19_01_handshake
  path: long_held_first_cmu_18_01_19_01_handshake.safetensors
  split: train
  tags: *id012
  contact_kinds: *id001
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 18_01.bvh + 19_01.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: long_held_first_cmu_18_04_19_04_pull
  path: long_held_first_cmu_18_04_19_04_pull.safetensors
  split: train
  tags: *id013
  contact_kinds: *id002
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 18_04.bvh + 19_04.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: long_held_last_cmu_18_07_19_07_lead
  path: long_held_last_cmu_18_07_19_07_lead.safetensors
  split: train
  tags: *id014
  contact_kinds: *id003
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 18_07.bvh + 19_07.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: long_held_last_cmu_20_02_21_02_link_arms
  path: long_held_last_cmu_20_02_21_02_link_arms.safetensors
  split: train
  tags: *id015
  contact_kinds: *id004
  penetration_max_mm: 60.6
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 20_02.bvh + 21_02.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: long_held_first_cmu_20_11_21_11_high_five
  path: long_held_first_cmu_20_11_21_11_high_five.safetensors
  split: train
  tags: *id016
  contact_kinds: *id005
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 20_11.bvh + 21_11.bvh (first frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: long_held_last_cmu_20_11_21_11_high_five
  path: long_held_last_cmu_20_11_21_11_high_five.safetensors
  split: train
  tags: *id017
  contact_kinds: *id005
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 20_11.bvh + 21_11.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: long_held_last_cmu_22_12_23_12_stumble
  path: long_held_last_cmu_22_12_23_12_stumble.safetensors
  split: train
  tags: *id018
  contact_kinds: *id006
  penetration_max_mm: 26.5
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 22_12.bvh + 23_12.bvh (last frame held)
  licence: 'CMU Graphics Lab Motion Capture Database terms (mocap.cs.cmu.edu): free for research; may be included in commercial products, not resold as data; BVH conversion by Bruce Hahne (cgspeed)'
- name: long_rest_pose_pair_80cm
  path: long_rest_pose_pair_80cm.safetensors
  split: train
  tags: *id019
  contact_kinds: *id020
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 'generated: the humanoid''s rest pose'
  licence: generated by duet (no third-party data)
- name: long_rest_pose_pair_120cm
  path: long_rest_pose_pair_120cm.safetensors
  split: train
  tags: *id021
  contact_kinds: *id022
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 'generated: the humanoid''s rest pose'
  licence: generated by duet (no third-party data)
- name: long_rest_pose_pair_160cm
  path: long_rest_pose_pair_160cm.safetensors
  split: train
  tags: *id023
  contact_kinds: *id024
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 'generated: the humanoid''s rest pose'
  licence: generated by duet (no third-party data)
- name: long_raised_arm_pair_100cm
  path: long_raised_arm_pair_100cm.safetensors
  split: train
  tags: *id025
  contact_kinds: *id026
  penetration_max_mm: 0.0
  contact_frames: ''
  contact_share: 0.0
  characters: 2
  frames: 301
  duration_s: 10.0
  synthetic: true
  source: 'generated: the pose of the node''s throw test (waving_pair(0.0))'
  licence: generated by duet (no third-party data)
