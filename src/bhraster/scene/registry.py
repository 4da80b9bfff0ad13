"""The registry of built-in scenes: `bhraster render NAME`, `bhraster gallery`, the web page's scene list.

A built-in scene is a function (width, height) -> (Scene, Camera), width and height in pixels, defined
in one module of bhraster.scene.builtin (one module per family) and registered there with
``@builtin_scene(NAME, family=...)``. Scenes are listed family by family (FAMILIES), each family in
its order of registration: the order of `bhraster gallery`, the benchmarks and the web page's list.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable


@dataclass(frozen=True)
class BuiltinScene:
    """One registered scene: its name, its builder (width, height) -> (Scene, Camera), its family
    ("default", "paper", "motion" or "kerr") and whether `bhraster gallery` draws it."""

    name: str
    build: Callable
    family: str
    gallery: bool


#: The families of built-in scenes, in the order they are listed ("kerr": around a spinning hole).
FAMILIES = ("default", "paper", "motion", "kerr")
#: name -> BuiltinScene, in the order of registration.
SCENES: dict[str, BuiltinScene] = {}


def builtin_scene(name: str, family: str, gallery: bool = False) -> Callable:
    """Decorator registering a builder (width, height) -> (Scene, Camera) as the built-in scene `name`;
    the builder is returned unchanged. A name registered twice or an unknown family raises ValueError."""
    if family not in FAMILIES:
        raise ValueError(f"unknown family {family!r} of built-in scene {name!r} (known: {', '.join(FAMILIES)})")

    def register(build: Callable) -> Callable:
        if name in SCENES:
            raise ValueError(f"built-in scene {name!r} registered twice")
        SCENES[name] = BuiltinScene(name, build, family, gallery)
        return build

    return register


def listed() -> list[BuiltinScene]:
    """Every registered scene, family by family (FAMILIES), each family in its order of registration."""
    return [s for family in FAMILIES for s in SCENES.values() if s.family == family]
