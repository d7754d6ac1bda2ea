"""The HTML report builder: one self-contained page per results folder, see :func:`build_report`."""

from .build import build_report

__all__ = ["build_report"]
