"""The paper's scenes (Yamashita 2016, Table 3 and Figs. 8–17) as built-in scenes, its Table 3
benchmark, and the gallery."""

from .scenes import PAPER_SCENES, paper_scene

__all__ = ["PAPER_SCENES", "paper_scene"]
