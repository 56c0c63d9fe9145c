"""Backends behind optional extras: ``yolo`` (ultralytics YOLO11-seg, in
:mod:`~torchnav.perception.yolo_detector`) and ``rfdetr`` (RF-DETR-Seg, in
:mod:`~torchnav.perception.rfdetr_detector`).

Without the extra installed, asking for the backend raises an ``ImportError`` naming
the pip extra to install.

>>> EXTRAS["yolo"]
('ultralytics', 'yolo')
"""

from __future__ import annotations

import importlib.util

# backend -> (python package, pip extra of torchnav)
EXTRAS: dict[str, tuple[str, str]] = {"yolo": ("ultralytics", "yolo"),
                                      "rfdetr": ("rfdetr", "rfdetr")}


def require_extra(backend: str) -> None:
    """Raise ``ImportError`` naming the pip extra if ``backend``'s package is missing."""
    package, extra = EXTRAS[backend]
    if importlib.util.find_spec(package) is None:
        raise ImportError(f"backend={backend!r} needs the {package!r} package: "
                          f"pip install torchnav[{extra}]")
