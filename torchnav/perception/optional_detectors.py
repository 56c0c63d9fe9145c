"""Backends behind optional extras: ``yolo`` (ultralytics YOLO11-seg) and ``rfdetr``
(RF-DETR-Seg).

Without the extra installed, asking for the backend raises an ``ImportError`` naming
the pip extra to install. The adapters themselves (user checkpoint -> the
:class:`~torchnav.perception.detector.Detector` contract) are not written yet: with the
package present, the backend raises ``NotImplementedError``.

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


class _OptionalDetector(Detector):
    backend = ""

    def __init__(self, checkpoint: str | None = None, **options):
        super().__init__()
        require_extra(self.backend)
        raise NotImplementedError(f"backend={self.backend!r}: the adapter is not written yet")


class YoloDetector(_OptionalDetector):
    """YOLO11-seg (ultralytics) backend; needs ``pip install torchnav[yolo]``."""

    backend = "yolo"


class RFDETRDetector(_OptionalDetector):
    """RF-DETR-Seg backend; needs ``pip install torchnav[rfdetr]``."""

    backend = "rfdetr"
