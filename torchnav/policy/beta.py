"""``IndependentBeta``: a Beta distribution per goal coordinate, for goals in [0, 1]^2.

``log_prob`` clamps its argument ``eps`` inside (0, 1) (a float32 sample can land on
an end), and the deterministic sample is the mean.
"""

from __future__ import annotations

import torch
from torch import distributions as D


class IndependentBeta(D.Independent):
    """Product of Betas over the last dim; see the module doc.

    Args:
        concentration1: (..., D) first concentrations (alpha, > 0).
        concentration0: (..., D) second concentrations (beta, > 0).
        eps: ``log_prob`` clamps its argument to [eps, 1 - eps].

    Examples:
        >>> d = IndependentBeta(torch.ones(2, 2), torch.ones(2, 2))  # uniform on the square
        >>> d.log_prob(torch.tensor([[0.5, 0.5], [0.0, 1.0]])).tolist()
        [0.0, 0.0]
        >>> d.deterministic_sample.tolist()
        [[0.5, 0.5], [0.5, 0.5]]
    """

    def __init__(self, concentration1: torch.Tensor, concentration0: torch.Tensor,
                 eps: float = 1e-4):
        super().__init__(D.Beta(concentration1, concentration0, validate_args=False), 1,
                         validate_args=False)
        self.eps = eps

    def log_prob(self, value: torch.Tensor) -> torch.Tensor:
        return super().log_prob(value.clamp(self.eps, 1.0 - self.eps))

    @property
    def deterministic_sample(self) -> torch.Tensor:
        return self.mean
