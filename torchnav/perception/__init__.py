"""Perception: projection of depth and semantics into the top-down semantic map."""
