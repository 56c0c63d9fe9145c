"""``IndependentSigmoidGaussian``: SemExp's continuous goal, sigmoid of a diagonal Gaussian.

SemExp samples ``z ~ N(loc, scale)`` per goal coordinate and sends ``sigmoid(z)`` to the
planner. Unlike a Beta with concentrations >= 1, this family becomes U-shaped (mass at
the local map's edges, i.e. far goals) as ``scale`` grows. ``log_prob`` takes the goal
in [0, 1] and includes the sigmoid's Jacobian; the deterministic sample is
``sigmoid(loc)``, the goal of the Gaussian's mode.
"""

from __future__ import annotations

import torch
from torch import distributions as D


class IndependentSigmoidGaussian(D.Independent):
    """Product over the last dim of ``sigmoid(N(loc, scale))``; see the module doc.

    Args:
        loc: (..., D) means of the Gaussian before the sigmoid.
        scale: (..., D) standard deviations of the Gaussian (> 0).

    Examples:
        >>> d = IndependentSigmoidGaussian(torch.zeros(1, 2), torch.ones(1, 2))
        >>> round(float(d.log_prob(torch.tensor([[0.5, 0.5]]))), 4)  # 2 * (log N(0) - log 0.25)
        0.9347
        >>> d.deterministic_sample.tolist()
        [[0.5, 0.5]]
    """

    def __init__(self, loc: torch.Tensor, scale: torch.Tensor):
        base = D.TransformedDistribution(D.Normal(loc, scale, validate_args=False),
                                         [D.SigmoidTransform()], validate_args=False)
        super().__init__(base, 1, validate_args=False)
        self.loc = loc

    @property
    def deterministic_sample(self) -> torch.Tensor:
        return torch.sigmoid(self.loc)
