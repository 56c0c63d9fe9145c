name: vit  # torchvision VisionTransformer: ViT-Base, map cut into 4 x 4 = 16 patches
pool: 2
patches_per_side: 4
vit_layers: 12
vit_heads: 12
vit_width: 768
vit_mlp: 3072
weights: null  # e.g. torchvision's vit_b_16 state dict: patch kernel and positions resized
