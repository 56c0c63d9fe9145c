name: standard  # map_std: local 4 + pooled global 4 + 16 semantic channels
