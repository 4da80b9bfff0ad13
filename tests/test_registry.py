"""The registry of built-in scenes (bhraster.scene.registry) and the import graph around it."""

import subprocess
import sys

import pytest

from bhraster.scene import registry
from bhraster.scene.builtin import BUILTIN, GALLERY_SCENES

NAMES = ["default", "stars", "teapot-lines", "lattice", "teapot", "earth", "galaxy", "disc", "shuttle", "train",
         "fig17", "triangle", "disc-classic", "disc-sky", "fall", "orbit-ship", "teapot-fast", "kerr-disc",
         "kerr-teapot"]


def test_names_and_order():
    assert list(BUILTIN) == NAMES
    assert list(GALLERY_SCENES) == [n for n in NAMES if registry.SCENES[n].family == "paper" and n != "disc-sky"]


def test_duplicate_name_and_unknown_family_refused():
    with pytest.raises(ValueError, match="registered twice"):
        registry.builtin_scene("teapot", family="paper")(lambda w, h: None)
    with pytest.raises(ValueError, match="unknown family"):
        registry.builtin_scene("x-new", family="nope")
    assert "x-new" not in registry.SCENES


def test_scene_package_does_not_import_paper():
    """bhraster.scene (with its built-in scenes) sits below bhraster.paper: importing it loads no paper
    module (the paper's benchmark and gallery import the scenes, never the other way round)."""
    code = ("import sys, bhraster.scene.builtin; "
            "bad = [m for m in sys.modules if m.startswith('bhraster.paper')]; assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)
