"""Videos: a camera moving along a path through a scene, rendered frame by frame to an MP4.

    from bhraster.scene.builtin import BUILTIN
    from bhraster.video import orbit, render_video

    scene, camera = BUILTIN["default"](640, 360)
    render_video(scene, orbit(camera, seconds=8), "orbit.mp4", fps=24)

Camera paths (`paths`): `orbit`, `fall`, `load_keyframes` (TOML [[keyframe]] tables), `camera_path`
(a name or a file). Frames are seen by static viewers (the documented camera); see `paths` for units.
Writing (`writer`): `render_video`, `VideoWriter` (H.264 yuv420p through imageio-ffmpeg, atomic).
The command line is `bhraster video` (bhraster.cli.video).
"""

from .paths import (FALL_END_RADIUS, CameraPath, camera_path, fall, fall_radius, keyframes_from_dict,
                    load_keyframes, orbit, scaled)
from .writer import VideoWriter, even_size, render_video

__all__ = ["CameraPath", "orbit", "fall", "fall_radius", "load_keyframes", "keyframes_from_dict", "camera_path",
           "scaled", "render_video", "VideoWriter", "even_size", "FALL_END_RADIUS"]
