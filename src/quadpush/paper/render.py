"""Figure 5: six snapshots of one unseen-chair rollout, rendered offscreen.

The MCAP log keeps base and object poses only, so the logged episode is re-simulated
with the evaluation code to recover every joint angle: MuJoCo C is deterministic, and
the re-simulation is checked against the log. Snapshots are rendered with
mujoco.Renderer from a visual copy of the same scene (evaluation models drop visuals).
MuJoCo binds its OpenGL backend when it is imported, from MUJOCO_GL: egl (a GPU
driver, or Mesa's EGL on CPU) or osmesa (Mesa's software OSMesa).
"""

from __future__ import annotations

import logging
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

GL_HINT = ("Set MUJOCO_GL=egl (a GPU driver, or Debian's libegl1, libegl-mesa0 and libgl1-mesa-dri on CPU) "
           "or MUJOCO_GL=osmesa (Debian's libosmesa6) before MuJoCo is imported.")


class GLUnavailable(RuntimeError):
    """No OpenGL for offscreen rendering."""

    @classmethod
    def because(cls, err: BaseException) -> GLUnavailable:
        backend = os.environ.get("MUJOCO_GL", "")
        return cls(f"no OpenGL for offscreen rendering (MUJOCO_GL={backend!r}: {type(err).__name__}: {err}). {GL_HINT}")


try:
    import mujoco
except (AttributeError, ImportError, OSError) as err:  # PyOpenGL, when MUJOCO_GL's library is missing
    raise GLUnavailable.because(err) from err

import numpy as np  # noqa: E402
from matplotlib import rc_context  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from quadpush.evaluation.mcap_log import read_poses  # noqa: E402
from quadpush.evaluation.pushing_eval import cell_env, rollout_rows  # noqa: E402
from quadpush.objects.decompose import Prototype, load_prototypes  # noqa: E402
from quadpush.objects.variants import ObjectVariant, read_variant_table  # noqa: E402
from quadpush.paper.figures import STYLE, save  # noqa: E402
from quadpush.robots.registry import get_robot  # noqa: E402
from quadpush.scene import OBJECT_BODY, build_scene  # noqa: E402
from quadpush.sim.backend import PhysicsBackend  # noqa: E402
from quadpush.sim.layout import scene_layout  # noqa: E402

log = logging.getLogger(__name__)
FRAMES = 6
COLUMNS = 3  # of the snapshot grid
FRAME_SIZE = (480, 640)  # height, width [px]; at most the scene's offscreen buffer (720, 1280)
OBJECT_RGBA = (0.85, 0.45, 0.15, 1.0)
ROBOT_RGBA = (0.30, 0.36, 0.45, 1.0)
FLOOR_MATERIAL = "grid"  # quadpush.scene's floor: matte here, its reflections read as extra objects
CAMERA_DISTANCE = 2.6  # [m] at size_scale 1
CAMERA_ELEVATION = -45.0  # [deg], looking down
LOG_TOLERANCE = 1e-3  # [m] re-simulated vs logged positions (the log holds float32)


@dataclass(frozen=True)
class Rollout:
    times: np.ndarray  # (T + 1,) [s]: the reset, then the end of each high-level step
    qpos: np.ndarray  # (T + 1, nq) full state at those times
    goal: tuple[float, float, float]  # x, y [m], yaw [rad]


def offscreen_renderer(model: mujoco.MjModel, height: int, width: int) -> mujoco.Renderer:
    """A mujoco.Renderer, or GLUnavailable saying how to get one."""
    try:
        return mujoco.Renderer(model, height, width)
    except (ValueError, TypeError):  # bad arguments (e.g. larger than the offscreen buffer): ours
        raise
    except Exception as err:  # each GL backend fails its own way (FatalError, AttributeError, ...)
        raise GLUnavailable.because(err) from err


def _record_states(backend: PhysicsBackend) -> list[np.ndarray]:
    """World 0's qpos now and after every backend step from now on.

    PushingEnv resets a world inside the step that ends its episode, so the episode's
    last state is only seen from the backend.
    """
    states = [backend.qpos[0].numpy().copy()]
    step = backend.step

    def recording_step() -> None:
        step()
        states.append(backend.qpos[0].numpy().copy())

    backend.step = recording_step  # type: ignore[method-assign]
    return states


def resimulate(robot: str, rows: Sequence[ObjectVariant], prototypes: Mapping[str, Prototype],
               walker_path: str | Path, policy_kind: str, policy_path: str | Path, cfg: Mapping,
               threads: int = 1) -> Rollout:
    """Run the first row's episode again exactly as evaluation did (`cfg`: the simulation,
    pushing, walker and robot_scale slices evaluation received).

    The whole cell is rolled out by evaluation's own loop: the policies act on the whole
    batch, and a batch of another size rounds differently, which a contact-rich episode
    amplifies (a one-world rerun of a trained Go1 episode ended at step 121 of 200).
    """
    env, policy = cell_env(robot, rows, prototypes, walker_path, policy_kind, policy_path, cfg, threads)
    states = _record_states(env.backend)
    records, _, _ = rollout_rows(env, policy)
    qpos = np.asarray(states[:: env.decimation][: records[0]["steps"] + 1])
    row = rows[0]
    return Rollout(np.arange(len(qpos)) * env.dt, qpos, (row.goal_x, row.goal_y, row.goal_yaw))


def check_against_log(rollout: Rollout, poses: Mapping[str, np.ndarray], object_qpos: int) -> float:
    """Largest robot or object position difference to the logged episode [m]; ValueError
    if the episodes differ (the code or an input changed since the rollout was logged)."""
    steps = len(poses["object"])
    if len(rollout.qpos) != steps + 1:
        raise ValueError(f"the re-simulated episode ran {len(rollout.qpos) - 1} steps, the logged one {steps}")
    deviation = max(float(np.abs(rollout.qpos[1:, 0:3] - poses["robot"][:, :3]).max()),
                    float(np.abs(rollout.qpos[1:, object_qpos : object_qpos + 3] - poses["object"][:, :3]).max()))
    if deviation > LOG_TOLERANCE:
        raise ValueError(f"the re-simulated episode departs from the logged one by {deviation:.3g} m")
    return deviation


def visual_model(robot: str, row: ObjectVariant, prototype: Prototype | None, colliders: str) -> mujoco.MjModel:
    """The scene of `row` with visuals (floor, goal marker), the object coloured, and the
    robot drawn as its collision geometry: what touches the object, and the same on
    every machine (the offline Menagerie copy's visual meshes are decimated, Go1's
    beyond recognition)."""
    spec = build_scene(robot, row, prototype, colliders=colliders, visual=True)
    for geom in spec.body(OBJECT_BODY).geoms:
        geom.rgba = OBJECT_RGBA
    for geom in spec.body(get_robot(robot).base_body).find_all(mujoco.mjtObj.mjOBJ_GEOM):
        if geom.contype or geom.conaffinity:
            geom.group, geom.material, geom.rgba = 0, "", ROBOT_RGBA
        else:
            spec.delete(geom)
    for light in spec.lights:  # the robots bring their own; one soft light looks the same for all
        spec.delete(light)
    spec.worldbody.add_light(pos=[0, 0, 6], dir=[0, 0, -1], cutoff=80.0, exponent=1.0, diffuse=[0.6] * 3,
                             specular=[0.1] * 3, castshadow=True)
    spec.visual.headlight.diffuse = (0.35, 0.35, 0.35)
    spec.visual.headlight.ambient = (0.25, 0.25, 0.25)
    floor = spec.material(FLOOR_MATERIAL)
    floor.reflectance, floor.specular = 0.0, 0.05
    return spec.compile()


def tracking_camera(lookat: np.ndarray, azimuth_deg: float, size_scale: float) -> mujoco.MjvCamera:
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = lookat
    camera.azimuth = azimuth_deg
    camera.elevation = CAMERA_ELEVATION
    camera.distance = CAMERA_DISTANCE * size_scale
    return camera


def render_frames(renderer: mujoco.Renderer, model: mujoco.MjModel, robot: str, rollout: Rollout,
                  steps: Sequence[int], size_scale: float) -> np.ndarray:
    """(len(steps), H, W, 3) images of the rollout at `steps`, the goal marker at the goal,
    from a camera behind and above the object (as seen from the goal), following it."""
    if model.nq != rollout.qpos.shape[1]:
        raise ValueError(f"the scene has nq {model.nq}, the rollout {rollout.qpos.shape[1]}")
    data = mujoco.MjData(model)
    layout = scene_layout(model, get_robot(robot).base_body)
    goal_x, goal_y, goal_yaw = rollout.goal
    data.mocap_pos[layout.goal_mocap] = (goal_x, goal_y, 0.0)
    data.mocap_quat[layout.goal_mocap] = (math.cos(goal_yaw / 2), 0.0, 0.0, math.sin(goal_yaw / 2))
    q = layout.object_qpos
    start = rollout.qpos[0, q : q + 2]
    azimuth = math.degrees(math.atan2(goal_y - start[1], goal_x - start[0]))
    frames = []
    for step in steps:
        data.qpos[:] = rollout.qpos[step]
        mujoco.mj_forward(model, data)
        renderer.update_scene(data, camera=tracking_camera(data.qpos[q : q + 3], azimuth, size_scale))
        frames.append(renderer.render())
    return np.stack(frames)


def figure5(frames: np.ndarray, times: Sequence[float]) -> Figure:
    """The snapshots in a grid, each labelled with its time in the episode."""
    rows = math.ceil(len(frames) / COLUMNS)
    height, width = frames.shape[1:3]
    with rc_context(STYLE):
        fig = Figure(figsize=(7.16, 7.16 * rows * height / (COLUMNS * width) + 0.2 * rows), layout="constrained")
        fig.get_layout_engine().set(w_pad=0.01, h_pad=0.01, wspace=0.01, hspace=0.01)
        axes = fig.subplots(rows, COLUMNS, squeeze=False).ravel()
        for ax in axes:
            ax.set_axis_off()
        for ax, frame, t in zip(axes, frames, times, strict=False):
            ax.imshow(frame)
            ax.set_title(f"t = {t:.1f} s", pad=2)
    return fig


def make_figure5(robot: str, policy_kind: str, walker_path: str | Path, policy_path: str | Path,
                 table_path: str | Path, prototype_paths: Sequence[str | Path], mcap_dir: str | Path, cfg: Mapping,
                 out_pdf: str | Path, out_png: str | Path, threads: int = 1) -> Figure:
    """Figure 5 from the first logged episode (row 0 of the table) of one unseen-suite
    evaluation; `cfg` as evaluation received it."""
    log_path = Path(mcap_dir) / "episode_0.mcap"
    if not log_path.is_file():
        raise FileNotFoundError(f"{log_path}: no logged episode to render (evaluation.mcap_episodes is 0?)")
    rows = read_variant_table(table_path)
    row = rows[0]
    prototypes = load_prototypes(prototype_paths)
    model = visual_model(robot, row, prototypes.get(row.prototype), cfg["simulation"]["colliders"])
    with offscreen_renderer(model, *FRAME_SIZE) as renderer:
        log.info("rendering with MUJOCO_GL=%r", os.environ.get("MUJOCO_GL", ""))
        rollout = resimulate(robot, rows, prototypes, walker_path, policy_kind, policy_path, cfg, threads)
        logged = read_poses(log_path)
        object_qpos = scene_layout(model, get_robot(robot).base_body).object_qpos
        deviation = check_against_log(rollout, logged, object_qpos)
        log.info("re-simulated %d steps of %s row 0; %.2g m from the log", len(rollout.qpos) - 1, table_path,
                 deviation)
        steps = np.linspace(0, len(rollout.qpos) - 1, FRAMES).round().astype(int)
        size_scale = cfg["robot_scale"]["size_scale"]
        frames = render_frames(renderer, model, robot, rollout, steps, size_scale)
    fig = figure5(frames, rollout.times[steps])
    save(fig, out_pdf, out_png)
    return fig
