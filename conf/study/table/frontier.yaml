# Table A3 of the seed paper: where the Frontier policy samples its goal. The paper ran it
# with RF-DETR-Seg at 480 aug. (its figures are Table 1's F RF-DETR-Seg row); ours with
# ground truth at 480 aug.
title: "A3: frontier goal selection"
paper_table: A3
reference: default
rows:
  default:
    label: "default"
    paper: Default
    eval: [policy=frontier, detector=gt, mapping=m480, mapping.augment=true]
  nearest:
    label: "nearest"
    paper: Nearest
    eval: [policy=frontier_nearest, detector=gt, mapping=m480, mapping.augment=true]
  farthest:
    label: "farthest"
    paper: Farthest
    eval: [policy=frontier_farthest, detector=gt, mapping=m480, mapping.augment=true]
