# The seed paper's findings, each tested by one or more paired comparisons of study rows
# ("<table>/<row>"): the per-episode contrast sum(plus) - sum(minus) of `metric`, expected
# `sign` +1 (plus is higher), -1 (plus is lower), or 0 with `margin` (the rows are within
# +-margin of each other: an equivalence claim). SR and SPL are fractions here (0.02 = 2
# points). A comparison is reproduced when its 95 % interval (the wider of over-episodes and
# resampling-houses) lies on the expected side (inside the margin for sign 0), contradicted
# when it lies on the other side (outside the margin), inconclusive otherwise; a finding is
# reproduced when all its comparisons are, contradicted when any is.
- id: a
  claim: "A better detector gives higher SR and SPL (ground truth > in-domain > off-domain; more detector noise, lower SR)"
  tests:
    - {plus: [perception/c_gt_480_aug], minus: [perception/c_learned_a_480_aug], metric: SR, sign: 1}
    - {plus: [perception/c_learned_a_480_aug], minus: [perception/c_learned_b_480_aug], metric: SR, sign: 1}
    - {plus: [perception/f_learned_a_480_aug], minus: [perception/f_learned_b_480_aug], metric: SPL, sign: 1}
    - {plus: [perception/c_gt_480_aug], minus: [perception/c_noisy_480_aug], metric: SR, sign: 1}
    - {plus: [perception/f_gt_480_aug], minus: [perception/f_noisy_480_aug], metric: SR, sign: 1}
    - {plus: [perception/c_noisy_miss005_480_aug], minus: [perception/c_noisy_miss04_480_aug], metric: SR, sign: 1}
    - {plus: [perception/f_noisy_miss005_480_aug], minus: [perception/f_noisy_miss04_480_aug], metric: SR, sign: 1}
    - {plus: [perception/c_noisy_fp0_480_aug], minus: [perception/c_noisy_fp025_480_aug], metric: SR, sign: 1}
    - {plus: [perception/f_noisy_fp0_480_aug], minus: [perception/f_noisy_fp025_480_aug], metric: SR, sign: 1}
    - {plus: [perception/c_noisy_blob0_480_aug], minus: [perception/c_noisy_blob01_480_aug], metric: SR, sign: 1}
    - {plus: [perception/f_noisy_blob0_480_aug], minus: [perception/f_noisy_blob01_480_aug], metric: SR, sign: 1}
    - {plus: [perception/c_noisy_like_a_480_aug], minus: [perception/c_noisy_like_b_480_aug], metric: SR, sign: 1}
    - {plus: [perception/f_noisy_like_a_480_aug], minus: [perception/f_noisy_like_b_480_aug], metric: SR, sign: 1}
- id: b
  claim: "The larger map (480) helps Corner more than Frontier"
  tests:
    - {plus: [perception/c_gt_480_aug, perception/f_gt_240_aug], minus: [perception/c_gt_240_aug, perception/f_gt_480_aug], metric: SR, sign: 1}
    - {plus: [perception/c_learned_a_480_aug, perception/f_learned_a_240_aug], minus: [perception/c_learned_a_240_aug, perception/f_learned_a_480_aug], metric: SR, sign: 1}
- id: c
  claim: "Map augmentation helps, most under the dynamic limits (D-SR)"
  tests:
    - {plus: [perception/c_gt_480_aug], minus: [perception/c_gt_480], metric: D-SR, sign: 1}
    - {plus: [perception/f_gt_480_aug], minus: [perception/f_gt_480], metric: D-SR, sign: 1}
    - {plus: [perception/c_learned_a_480_aug], minus: [perception/c_learned_a_480], metric: D-SR, sign: 1}
- id: d
  claim: "Compressed and standard observations are within about 0.5 SR points (tested at a 2-point margin)"
  tests:
    - {plus: [policy/compressed_discrete_vit_t2], minus: [policy/standard_discrete_vit_t2], metric: SR, sign: 0, margin: 0.02}
- id: e
  claim: "Continuous beats discrete actions in SPL without dynamic goal selection"
  tests:
    - {plus: [policy/compressed_continuous_vit_t2], minus: [policy/compressed_discrete_vit_t2], metric: SPL, sign: 1}
- id: f
  claim: "CNN and Transformer are close (tested at a 2-point SR margin)"
  tests:
    - {plus: [policy/compressed_discrete_cnn_t2], minus: [policy/compressed_discrete_vit_t2], metric: SR, sign: 0, margin: 0.02}
- id: g
  claim: "Reward type 1 beats type 2"
  tests:
    - {plus: [policy/compressed_discrete_vit_t1], minus: [policy/compressed_discrete_vit_t2], metric: SR, sign: 1}
- id: h
  claim: "Each test-time strategy helps (untrap helper, remapping mask, dynamic goal selection)"
  tests:
    - {plus: [testtime/continuous_all], minus: [testtime/continuous_no_untrap], metric: SR, sign: 1}
    - {plus: [testtime/continuous_all], minus: [testtime/continuous_no_remapping], metric: SR, sign: 1}
    - {plus: [testtime/discrete_all], minus: [testtime/discrete_no_dynamic_goal], metric: SPL, sign: 1}
- id: i
  claim: "PPO clip 0.2 beats 0.001"
  tests:
    - {plus: [ppo_clip/clip_0_2], minus: [ppo_clip/clip_0_001], metric: SR, sign: 1}
- id: j
  claim: "The main trends hold zero-shot on multifloor_val"
  tests:
    - {plus: [multifloor/frontier_gt_480_aug], minus: [multifloor/frontier_noisy_480_aug], metric: SR, sign: 1}
    - {plus: [multifloor/frontier_gt_480_aug], minus: [multifloor/frontier_gt_480], metric: D-SR, sign: 1}
    - {plus: [multifloor/frontier_gt_480_aug], minus: [multifloor/frontier_no_remapping], metric: SR, sign: 1}
    - {plus: [multifloor/frontier_gt_480_aug], minus: [multifloor/frontier_no_untrap], metric: SR, sign: 1}
    - {plus: [multifloor/frontier_gt_480_aug], minus: [multifloor/frontier_nearest], metric: SR, sign: 1}
    - {plus: [multifloor/corner_gt_480_aug, multifloor/frontier_gt_240_aug], minus: [multifloor/corner_gt_240_aug, multifloor/frontier_gt_480_aug], metric: SR, sign: 1}
    - {plus: [multifloor/continuous_all], minus: [multifloor/continuous_no_remapping], metric: SR, sign: 1}
- id: k
  claim: "Frontier selection: default beats nearest and farthest"
  tests:
    - {plus: [frontier/default], minus: [frontier/nearest], metric: SR, sign: 1}
    - {plus: [frontier/default], minus: [frontier/farthest], metric: SR, sign: 1}
- id: l
  claim: "The height map does not beat the obstacle map (A5)"
  tests:
    - {plus: [height_map/obstacle_map], minus: [height_map/height_map], metric: SR, sign: 1}
