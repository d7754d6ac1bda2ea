"""The HTML report builder: one self-contained page per results folder (:func:`build_report`), and one
per stored trial (:func:`build_trial_page`)."""

from .build import build_report
from .trial_page import build_trial_page

__all__ = ["build_report", "build_trial_page"]
