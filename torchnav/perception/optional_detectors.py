"""Backends behind optional extras: ``yolo`` (ultralytics YOLO11-seg, in
:mod:`~torchnav.perception.yolo_detector`) and ``rfdetr`` (RF-DETR-Seg).

Without the extra installed, asking for the backend raises an ``ImportError`` naming
the pip extra to install. The RF-DETR adapter (user checkpoint -> the
:class:`~torchnav.perception.detector.Detector` contract) is not written yet: with the
package present, that backend raises ``NotImplementedError``.

>>> EXTRAS["yolo"]
('ultralytics', 'yolo')
"""

from __future__ import annotations

import importlib.util

from torchnav.perception.detector import Detector

# backend -> (python package, pip extra of torchnav)
EXTRAS: dict[str, tuple[str, str]] = {"yolo": ("ultralytics", "yolo"),
                                      "rfdetr": ("rfdetr", "rfdetr")}


def require_extra(backend: str) -> None:
    """Raise ``ImportError`` naming the pip extra if ``backend``'s package is missing."""
    package, extra = EXTRAS[backend]
    if importlib.util.find_spec(package) is None:
        raise ImportError(f"backend={backend!r} needs the {package!r} package: "
                          f"pip install torchnav[{extra}]")


class RFDETRDetector(Detector):
    """RF-DETR-Seg backend; needs ``pip install torchnav[rfdetr]`` (adapter not written)."""

    def __init__(self, checkpoint: str | None = None, **options):
        super().__init__()
        require_extra("rfdetr")
        raise NotImplementedError("backend='rfdetr': the adapter is not written yet")
