"""The visual layer of pedaling: the linkage in a meshcat scene (live or as a standalone page).

It imports the core (`pedaling`); the core never imports it.
"""

from .page import standalone_html
from .scene import build_scene, cycle_animation

__all__ = ["build_scene", "cycle_animation", "standalone_html"]
