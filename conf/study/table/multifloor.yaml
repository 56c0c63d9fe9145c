# The multi-floor zero-shot check: the main trends of the other tables, on multifloor_val
# (two-storey houses; nothing was tuned on them). The paper has no figures for it. Each
# policy's rows are compared with that policy's gt 480 aug. row.
title: "Multi-floor zero-shot check (multifloor_val)"
reference: frontier_gt_480_aug
split: multifloor_val
train_frames: 2000
rows:
  frontier_gt_480_aug:
    label: "F gt 480 aug., all strategies"
    eval: [policy=frontier, detector=gt, mapping=m480, mapping.augment=true]
  frontier_nearest:
    label: "F nearest, gt 480 aug."
    eval: [policy=frontier_nearest, detector=gt, mapping=m480, mapping.augment=true]
  frontier_noisy_480_aug:
    label: "F noisy 480 aug."
    eval: [policy=frontier, detector=noisy, mapping=m480, mapping.augment=true]
  frontier_gt_480:
    label: "F gt 480, no aug."
    eval: [policy=frontier, detector=gt, mapping=m480, mapping.augment=false]
  frontier_no_remapping:
    label: "F gt 480 aug., no remapping mask"
    eval: [policy=frontier, detector=gt, mapping=m480, mapping.augment=true, enhance=no_remapping]
  frontier_no_untrap:
    label: "F gt 480 aug., no untrap helper"
    eval: [policy=frontier, detector=gt, mapping=m480, mapping.augment=true, enhance=no_untrap]
  corner_gt_480_aug:
    label: "C gt 480 aug."
    eval: [policy=corner, detector=gt, mapping=m480, mapping.augment=true]
    vs: corner_gt_480_aug
  corner_gt_240_aug:
    label: "C gt 240 aug."
    eval: [policy=corner, detector=gt, mapping=m240, mapping.augment=true]
    vs: corner_gt_480_aug
  frontier_gt_240_aug:
    label: "F gt 240 aug."
    eval: [policy=frontier, detector=gt, mapping=m240, mapping.augment=true]
  continuous_all:
    label: "RL (continuous), all strategies"
    train: [experiment=policy_compressed_continuous_vit_type2]
    eval: [enhance=all]
  continuous_no_remapping:
    label: "RL (continuous), no remapping mask"
    train: [experiment=policy_compressed_continuous_vit_type2]
    eval: [enhance=no_remapping]
    vs: continuous_all
