# Table 1 of the seed paper: perception (detector x map size x augmentation) for the Corner
# (C) and Frontier (F) goal policies. Our detectors for the paper's: ground truth (an upper
# bound the paper has no row for); `learned` trained on domain A frames (in-domain, the
# FT-MRCNN analogue, outputs/detector_A.pt) and on domain B run on A (off-domain, the
# off-the-shelf MRCNN analogue, outputs/detector_B.pt); torchvision Mask R-CNN with a
# fine-tuned (outputs/maskrcnn_A.pt) or COCO checkpoint (outputs/maskrcnn_coco.pt); the
# noisy error model at its default rates, at several miss, false-positive and blob rates
# (the dose-responses; no anchor in the paper) and at the rates measured for the
# learned detectors
# (recipes/calibrate_noise.py writes conf/stages/detector/noisy_like_learned_{a,b}.yaml);
# learned A with a per-pixel score threshold of 0.5 (compared with learned A without one:
# do fewer, surer detections stop fewer episodes at a false positive?).
# YOLO11n-seg trained in-domain (recipes/train_yolo.py, outputs/yolo11n_seg_A.pt); RedNet
# and RF-DETR have no row (RF-DETR's training does not fit this CPU: docs/detectors.md).
# Rows whose checkpoint is missing show as such in `status=true` and are skipped.
# The reference is ground truth at 480 aug. (the paper's is FT-MRCNN, which needs a trained
# checkpoint); each policy's rows are compared with that policy's reference.
title: "Table 1: perception (detector x map size x augmentation)"
paper_table: "1"
reference: c_gt_480_aug
dose_axes:
  miss: "noisy detector's instance miss rate (its other error rates at their defaults)"
  false_positive: "noisy detector's false-positive rate: a non-goal object called a goal (others at their defaults)"
  blob: "noisy detector's blob rate: per frame, a disc of background called a goal category (others at their defaults)"
rows:
  c_gt_480_aug:
    label: "C gt 480 aug."
    eval: [policy=corner, detector=gt, mapping=m480, mapping.augment=true]
  c_gt_240_aug:
    label: "C gt 240 aug."
    eval: [policy=corner, detector=gt, mapping=m240, mapping.augment=true]
  c_gt_480:
    label: "C gt 480"
    eval: [policy=corner, detector=gt, mapping=m480, mapping.augment=false]
  c_noisy_480_aug:
    label: "C noisy (default rates) 480 aug."
    dose: [[miss, Corner, 0.1], [false_positive, Corner, 0.02], [blob, Corner, 0.02]]
    eval: [policy=corner, detector=noisy, mapping=m480, mapping.augment=true]
  c_noisy_miss005_480_aug:
    label: "C noisy miss 0.05 480 aug."
    dose: [miss, Corner, 0.05]
    eval: [policy=corner, detector=noisy, +detector.options.noise.miss_rate=0.05, mapping=m480, mapping.augment=true]
  c_noisy_miss02_480_aug:
    label: "C noisy miss 0.2 480 aug."
    dose: [miss, Corner, 0.2]
    eval: [policy=corner, detector=noisy, +detector.options.noise.miss_rate=0.2, mapping=m480, mapping.augment=true]
  c_noisy_miss04_480_aug:
    label: "C noisy miss 0.4 480 aug."
    dose: [miss, Corner, 0.4]
    eval: [policy=corner, detector=noisy, +detector.options.noise.miss_rate=0.4, mapping=m480, mapping.augment=true]
  c_noisy_fp0_480_aug:
    label: "C noisy false positives 0.0 480 aug."
    dose: [false_positive, Corner, 0.0]
    eval: [policy=corner, detector=noisy, +detector.options.noise.false_positive_rate=0.0, mapping=m480, mapping.augment=true]
  c_noisy_fp01_480_aug:
    label: "C noisy false positives 0.1 480 aug."
    dose: [false_positive, Corner, 0.1]
    eval: [policy=corner, detector=noisy, +detector.options.noise.false_positive_rate=0.1, mapping=m480, mapping.augment=true]
  c_noisy_fp025_480_aug:
    label: "C noisy false positives 0.25 480 aug."
    dose: [false_positive, Corner, 0.25]
    eval: [policy=corner, detector=noisy, +detector.options.noise.false_positive_rate=0.25, mapping=m480, mapping.augment=true]
  c_noisy_blob0_480_aug:
    label: "C noisy blob rate 0.0 480 aug."
    dose: [blob, Corner, 0.0]
    eval: [policy=corner, detector=noisy, +detector.options.noise.blob_rate=0.0, mapping=m480, mapping.augment=true]
  c_noisy_blob01_480_aug:
    label: "C noisy blob rate 0.1 480 aug."
    dose: [blob, Corner, 0.1]
    eval: [policy=corner, detector=noisy, +detector.options.noise.blob_rate=0.1, mapping=m480, mapping.augment=true]
  c_noisy_misses_only_480_aug:
    label: "C noisy, misses only (no false positives, blobs or confusions) 480 aug."
    eval: [policy=corner, detector=noisy, +detector.options.noise.false_positive_rate=0.0, +detector.options.noise.blob_rate=0.0, "+detector.options.noise.confusion=[]", mapping=m480, mapping.augment=true]
  c_noisy_like_a_480_aug:
    label: "C noisy at learned A's measured rates 480 aug."
    eval: [policy=corner, detector=noisy_like_learned_a, mapping=m480, mapping.augment=true]
    needs: [conf/stages/detector/noisy_like_learned_a.yaml]
  c_noisy_like_b_480_aug:
    label: "C noisy at learned B's measured rates 480 aug."
    eval: [policy=corner, detector=noisy_like_learned_b, mapping=m480, mapping.augment=true]
    needs: [conf/stages/detector/noisy_like_learned_b.yaml]
  c_learned_a_480_aug:
    label: "C learned A (in-domain) 480 aug."
    paper: C FT-MRCNN 480 aug
    eval: [policy=corner, detector=learned, detector.options.checkpoint=outputs/detector_A.pt, mapping=m480, mapping.augment=true]
    needs: [outputs/detector_A.pt]
  c_learned_a_240_aug:
    label: "C learned A (in-domain) 240 aug."
    paper: C FT-MRCNN 240 aug
    eval: [policy=corner, detector=learned, detector.options.checkpoint=outputs/detector_A.pt, mapping=m240, mapping.augment=true]
    needs: [outputs/detector_A.pt]
  c_learned_a_480:
    label: "C learned A (in-domain) 480"
    paper: C FT-MRCNN 480 no aug
    eval: [policy=corner, detector=learned, detector.options.checkpoint=outputs/detector_A.pt, mapping=m480, mapping.augment=false]
    needs: [outputs/detector_A.pt]
  c_learned_b_480_aug:
    label: "C learned B (off-domain) 480 aug."
    paper: C MRCNN 480 aug
    eval: [policy=corner, detector=learned, detector.options.checkpoint=outputs/detector_B.pt, mapping=m480, mapping.augment=true]
    needs: [outputs/detector_B.pt]
  c_learned_a_t05_480_aug:
    label: "C learned A, pixel score >= 0.5, 480 aug."
    eval: [policy=corner, detector=learned, detector.options.checkpoint=outputs/detector_A.pt, +detector.options.score_threshold=0.5, mapping=m480, mapping.augment=true]
    vs: c_learned_a_480_aug
    needs: [outputs/detector_A.pt]
  c_yolo_a_480_aug:
    label: "C YOLO11n-seg trained on A 480 aug."
    paper: C FT-MRCNN 480 aug
    eval: [policy=corner, detector=yolo, detector.options.checkpoint=outputs/yolo11n_seg_A.pt, mapping=m480, mapping.augment=true]
    needs: [outputs/yolo11n_seg_A.pt]
  c_maskrcnn_a_480_aug:
    label: "C Mask R-CNN fine-tuned A 480 aug."
    paper: C FT-MRCNN 480 aug
    eval: [policy=corner, detector=maskrcnn, detector.options.checkpoint=outputs/maskrcnn_A.pt, mapping=m480, mapping.augment=true]
    needs: [outputs/maskrcnn_A.pt]
  c_maskrcnn_coco_480_aug:
    label: "C Mask R-CNN COCO 480 aug."
    paper: C MRCNN 480 aug
    eval: [policy=corner, detector=maskrcnn, detector.options.checkpoint=outputs/maskrcnn_coco.pt, mapping=m480, mapping.augment=true]
    needs: [outputs/maskrcnn_coco.pt]
  f_gt_480_aug:
    label: "F gt 480 aug."
    eval: [policy=frontier, detector=gt, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_gt_240_aug:
    label: "F gt 240 aug."
    eval: [policy=frontier, detector=gt, mapping=m240, mapping.augment=true]
    vs: f_gt_480_aug
  f_gt_480:
    label: "F gt 480"
    eval: [policy=frontier, detector=gt, mapping=m480, mapping.augment=false]
    vs: f_gt_480_aug
  f_noisy_480_aug:
    label: "F noisy (default rates) 480 aug."
    dose: [[miss, Frontier, 0.1], [false_positive, Frontier, 0.02], [blob, Frontier, 0.02]]
    eval: [policy=frontier, detector=noisy, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_miss005_480_aug:
    label: "F noisy miss 0.05 480 aug."
    dose: [miss, Frontier, 0.05]
    eval: [policy=frontier, detector=noisy, +detector.options.noise.miss_rate=0.05, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_miss02_480_aug:
    label: "F noisy miss 0.2 480 aug."
    dose: [miss, Frontier, 0.2]
    eval: [policy=frontier, detector=noisy, +detector.options.noise.miss_rate=0.2, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_miss04_480_aug:
    label: "F noisy miss 0.4 480 aug."
    dose: [miss, Frontier, 0.4]
    eval: [policy=frontier, detector=noisy, +detector.options.noise.miss_rate=0.4, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_fp0_480_aug:
    label: "F noisy false positives 0.0 480 aug."
    dose: [false_positive, Frontier, 0.0]
    eval: [policy=frontier, detector=noisy, +detector.options.noise.false_positive_rate=0.0, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_fp01_480_aug:
    label: "F noisy false positives 0.1 480 aug."
    dose: [false_positive, Frontier, 0.1]
    eval: [policy=frontier, detector=noisy, +detector.options.noise.false_positive_rate=0.1, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_fp025_480_aug:
    label: "F noisy false positives 0.25 480 aug."
    dose: [false_positive, Frontier, 0.25]
    eval: [policy=frontier, detector=noisy, +detector.options.noise.false_positive_rate=0.25, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_blob0_480_aug:
    label: "F noisy blob rate 0.0 480 aug."
    dose: [blob, Frontier, 0.0]
    eval: [policy=frontier, detector=noisy, +detector.options.noise.blob_rate=0.0, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_blob01_480_aug:
    label: "F noisy blob rate 0.1 480 aug."
    dose: [blob, Frontier, 0.1]
    eval: [policy=frontier, detector=noisy, +detector.options.noise.blob_rate=0.1, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_misses_only_480_aug:
    label: "F noisy, misses only (no false positives, blobs or confusions) 480 aug."
    eval: [policy=frontier, detector=noisy, +detector.options.noise.false_positive_rate=0.0, +detector.options.noise.blob_rate=0.0, "+detector.options.noise.confusion=[]", mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
  f_noisy_like_a_480_aug:
    label: "F noisy at learned A's measured rates 480 aug."
    eval: [policy=frontier, detector=noisy_like_learned_a, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
    needs: [conf/stages/detector/noisy_like_learned_a.yaml]
  f_noisy_like_b_480_aug:
    label: "F noisy at learned B's measured rates 480 aug."
    eval: [policy=frontier, detector=noisy_like_learned_b, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
    needs: [conf/stages/detector/noisy_like_learned_b.yaml]
  f_learned_a_480_aug:
    label: "F learned A (in-domain) 480 aug."
    paper: F FT-MRCNN 480 aug
    eval: [policy=frontier, detector=learned, detector.options.checkpoint=outputs/detector_A.pt, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
    needs: [outputs/detector_A.pt]
  f_learned_a_240_aug:
    label: "F learned A (in-domain) 240 aug."
    paper: F FT-MRCNN 240 aug
    eval: [policy=frontier, detector=learned, detector.options.checkpoint=outputs/detector_A.pt, mapping=m240, mapping.augment=true]
    vs: f_gt_480_aug
    needs: [outputs/detector_A.pt]
  f_learned_a_480:
    label: "F learned A (in-domain) 480"
    paper: F FT-MRCNN 480 no aug
    eval: [policy=frontier, detector=learned, detector.options.checkpoint=outputs/detector_A.pt, mapping=m480, mapping.augment=false]
    vs: f_gt_480_aug
    needs: [outputs/detector_A.pt]
  f_learned_b_480_aug:
    label: "F learned B (off-domain) 480 aug."
    paper: F MRCNN 480 aug
    eval: [policy=frontier, detector=learned, detector.options.checkpoint=outputs/detector_B.pt, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
    needs: [outputs/detector_B.pt]
  f_learned_a_t05_480_aug:
    label: "F learned A, pixel score >= 0.5, 480 aug."
    eval: [policy=frontier, detector=learned, detector.options.checkpoint=outputs/detector_A.pt, +detector.options.score_threshold=0.5, mapping=m480, mapping.augment=true]
    vs: f_learned_a_480_aug
    needs: [outputs/detector_A.pt]
  f_yolo_a_480_aug:
    label: "F YOLO11n-seg trained on A 480 aug."
    paper: F FT-MRCNN 480 aug
    eval: [policy=frontier, detector=yolo, detector.options.checkpoint=outputs/yolo11n_seg_A.pt, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
    needs: [outputs/yolo11n_seg_A.pt]
  f_maskrcnn_a_480_aug:
    label: "F Mask R-CNN fine-tuned A 480 aug."
    paper: F FT-MRCNN 480 aug
    eval: [policy=frontier, detector=maskrcnn, detector.options.checkpoint=outputs/maskrcnn_A.pt, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
    needs: [outputs/maskrcnn_A.pt]
  f_maskrcnn_coco_480_aug:
    label: "F Mask R-CNN COCO 480 aug."
    paper: F MRCNN 480 aug
    eval: [policy=frontier, detector=maskrcnn, detector.options.checkpoint=outputs/maskrcnn_coco.pt, mapping=m480, mapping.augment=true]
    vs: f_gt_480_aug
    needs: [outputs/maskrcnn_coco.pt]
