"""Headless video and snapshots of a run, replayed from its logged configurations.

Rendering uses MuJoCo's offscreen renderer; without a display poise selects
``MUJOCO_GL=egl`` (software EGL works here) unless the user chose a backend. Writing MP4 needs the
``video`` extra (imageio with its bundled ffmpeg).

The camera looks across the disturbance (:func:`across_camera`): its line of
sight is perpendicular to the push's (or the ball's) direction, so the sway
the push causes is seen side-on whatever its direction. While the push acts
it is drawn as a red arrow ending at the point it is applied to, its length
proportional to the force; every video frame carries the simulated time.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from poise.errors import install_hint
from poise.io import atomic_output
from poise.sim.disturbances import horizontal_direction, resolve_point
from poise.sim.simulator import RunResult, build_models

#: Frames per second of the videos.
FPS = 50
#: File endings the video writer understands (ffmpeg picks the container from it).
VIDEO_SUFFIXES = (".mp4", ".mkv", ".mov")
#: Camera distance from the robot's CoM (m) and elevation (deg, negative: from above): a fall stays in frame.
CAMERA_DISTANCE_M = 2.2
CAMERA_ELEVATION_DEG = -10.0
#: Arrow length at the push's peak force (m), and its width (m).
ARROW_LENGTH_M = 0.45
ARROW_WIDTH_M = 0.025
_ARROW_RGBA = np.array([0.9, 0.1, 0.1, 1.0], dtype=np.float32)


class VideoUnavailable(RuntimeError):
    """The video extra or a rendering backend is missing; the message says what to install or set."""


def require_video_extra() -> None:
    """Raise :class:`VideoUnavailable` (saying how to install it) unless the MP4 writer is installed."""
    try:
        import imageio.v2  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        raise VideoUnavailable(f"writing video needs imageio and ffmpeg; {install_hint('video')}") from None


def _renderer(model: mujoco.MjModel, width: int, height: int) -> mujoco.Renderer:
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as error:  # the GL backend's own errors vary by platform
        raise VideoUnavailable(f"cannot render offscreen ({error}); try MUJOCO_GL=egl or MUJOCO_GL=osmesa") from None


def across_camera(direction_deg: float, lookat_m: NDArray[np.float64]) -> mujoco.MjvCamera:
    """A free camera aimed at ``lookat_m`` with its line of sight perpendicular to ``direction_deg``.

    MuJoCo's free camera looks along (cos a·cos e, sin a·cos e, sin e) for
    azimuth a and elevation e; a = θ − 90° looks along the push direction θ
    turned a quarter clockwise, so a push at 0° (+x) is filmed from the
    robot's left (the shipped ``side`` camera's view) and one at 90° (+y)
    from behind.
    """
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.azimuth = direction_deg - 90.0
    camera.elevation = CAMERA_ELEVATION_DEG
    camera.distance = CAMERA_DISTANCE_M
    camera.lookat[:] = lookat_m
    return camera


def _add_segment(scene: mujoco.MjvScene, start_m: NDArray[np.float64], end_m: NDArray[np.float64]) -> None:
    """Append a red capsule from ``start_m`` to ``end_m`` to the scene's geoms (if there is room)."""
    if scene.ngeom >= scene.maxgeom:
        return
    geom = scene.geoms[scene.ngeom]
    mujoco.mjv_initGeom(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3), np.eye(3).ravel(), _ARROW_RGBA)
    mujoco.mjv_connector(geom, mujoco.mjtGeom.mjGEOM_CAPSULE, ARROW_WIDTH_M / 2, start_m, end_m)
    scene.ngeom += 1


def _add_arrow(scene: mujoco.MjvScene, tip_m: NDArray[np.float64], direction: NDArray[np.float64],
               length_m: float) -> None:
    """An arrow ending at ``tip_m`` along the horizontal ``direction``: a shaft and two barbs.

    Drawn from capsules, whose from-to placement is exact (MuJoCo 4.0's
    renderer draws its ARROW geom at half the connector's length). The barbs
    lie in the vertical plane of the push, the plane the camera faces.
    """
    head = min(0.35 * length_m, 0.12)
    up = np.array([0.0, 0.0, 1.0])
    _add_segment(scene, tip_m - length_m * direction, tip_m)
    for side in (1.0, -1.0):
        _add_segment(scene, tip_m, tip_m - head * (np.cos(0.5) * direction + side * np.sin(0.5) * up))


def _stamp_time(image: NDArray[np.uint8], time_s: float) -> NDArray[np.uint8]:
    """The image with ``t = 1.23 s`` written in its top-left corner."""
    from PIL import Image, ImageDraw, ImageFont

    picture = Image.fromarray(image)
    draw = ImageDraw.Draw(picture)
    try:
        font = ImageFont.load_default(size=max(12, image.shape[0] // 24))
    except TypeError:  # Pillow < 10.1: one bitmap size
        font = ImageFont.load_default()
    text = f"t = {time_s:.2f} s"
    left, top, right, bottom = draw.textbbox((10, 8), text, font=font)
    draw.rectangle((left - 4, top - 3, right + 4, bottom + 3), fill=(0, 0, 0))
    draw.text((10, 8), text, fill=(255, 255, 255), font=font)
    return np.asarray(picture)


def frames(result: RunResult, times_s: NDArray[np.float64], width: int = 640, height: int = 480,
           stamp_time: bool = False) -> list[NDArray[np.uint8]]:
    """Rendered RGB frames of the run at the given times (nearest logged sample), filmed across the push."""
    scenario = result.scenario
    sim_robot, _ = build_models(scenario)
    model = sim_robot.model
    data = mujoco.MjData(model)
    renderer = _renderer(model, width, height)
    log_time, qpos, force = result.log["time_s"], result.log["qpos"], result.log["push_force_n"]
    push = scenario.push
    point = resolve_point(model, sim_robot.spec, push.body, "push.body") if push is not None else None
    direction = horizontal_direction(scenario.disturbance_direction_deg)
    data.qpos[:] = qpos[0]
    mujoco.mj_forward(model, data)
    lookat = data.subtree_com[sim_robot.pelvis].copy()  # the CoM standing: a fixed camera shows the sway
    camera = across_camera(scenario.disturbance_direction_deg, lookat)
    images = []
    for t in times_s:
        i = int(min(np.searchsorted(log_time, t), log_time.size - 1))
        data.qpos[:] = qpos[i]
        mujoco.mj_forward(model, data)
        renderer.update_scene(data, camera=camera)
        magnitude = float(np.linalg.norm(force[i]))
        if point is not None and push is not None and magnitude > 0.0:
            _add_arrow(renderer.scene, point.world(data), direction, ARROW_LENGTH_M * magnitude / push.peak_n)
        image = renderer.render().copy()
        images.append(_stamp_time(image, float(log_time[i])) if stamp_time else image)
    renderer.close()
    return images


def write_video(result: RunResult, path: Path) -> Path:
    """An MP4 of the run at :data:`FPS` frames per second, real time, the simulated time on every frame."""
    require_video_extra()
    import imageio.v2 as imageio

    duration = result.simulated_s
    images = frames(result, np.arange(0.0, duration, 1.0 / FPS), stamp_time=True)
    path = Path(path)
    with atomic_output(path) as tmp:
        try:
            with imageio.get_writer(tmp, format="FFMPEG", mode="I", fps=FPS, codec="libx264",
                                    macro_block_size=8, quality=7) as writer:
                for image in images:
                    writer.append_data(image)
        except (ImportError, OSError, RuntimeError) as error:
            raise VideoUnavailable(f"cannot write {path.name} ({' '.join(str(error).split())[:200]})") from None
    return path


def snapshot_strip(result: RunResult, path: Path, times_s: NDArray[np.float64]) -> Path:
    """A PNG strip of frames side by side (the paper's Fig. 5 style), time stamped."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    images = frames(result, times_s, width=360, height=480)
    fig, axes = plt.subplots(1, len(images), figsize=(1.9 * len(images), 2.8))
    for ax, image, t in zip(np.atleast_1d(axes), images, times_s):
        ax.imshow(image)
        ax.set_title(f"{t:.2f} s", fontsize=8)
        ax.axis("off")
    fig.tight_layout(pad=0.2)
    with atomic_output(Path(path)) as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)
    return Path(path)
