"""Figures: every figure crlb draws, saved the same way (:func:`save_figure`)."""

from ._save import DPI, DRAFT_DPI, save_figure

__all__ = ["DPI", "DRAFT_DPI", "save_figure"]
