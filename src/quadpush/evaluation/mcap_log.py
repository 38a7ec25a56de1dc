"""MCAP rollout logs in Foxglove's well-known schemas (open as a 3D scene in Foxglove).

Per episode and high-level step: FrameTransforms world->robot, world->object and
world->goal on `/tf`, and a SceneUpdate drawing the object (cube, cylinder, or the
bounding box of a mesh) on `/scene`. Schemas come from foxglove-schemas-protobuf.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Pose_pb2 import Pose
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf.timestamp_pb2 import Timestamp
from mcap_protobuf.decoder import DecoderFactory
from mcap_protobuf.writer import Writer
from mcap.reader import make_reader

FRAMES = ("robot", "object", "goal")
TF_TOPIC, SCENE_TOPIC = "/tf", "/scene"


def _timestamp(seconds: float) -> Timestamp:
    ts = Timestamp()
    ts.FromNanoseconds(int(round(seconds * 1e9)))
    return ts


def _transform(seconds: float, child: str, pos: np.ndarray, quat_wxyz: np.ndarray) -> FrameTransform:
    w, x, y, z = (float(v) for v in quat_wxyz)
    return FrameTransform(
        timestamp=_timestamp(seconds), parent_frame_id="world", child_frame_id=child,
        translation=Vector3(x=float(pos[0]), y=float(pos[1]), z=float(pos[2])),
        rotation=Quaternion(x=x, y=y, z=z, w=w),
    )


class EpisodeLog:
    """Poses of one episode, collected step by step, written as one MCAP file."""

    def __init__(self, kind: str, size: np.ndarray):
        self.kind, self.size = kind, np.asarray(size, dtype=float)  # full extents (x, y, z)
        self.times: list[float] = []
        self.poses: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {f: [] for f in FRAMES}

    def add(self, seconds: float, poses: dict[str, tuple[np.ndarray, np.ndarray]]) -> None:
        self.times.append(seconds)
        for frame in FRAMES:
            pos, quat = poses[frame]
            self.poses[frame].append((np.asarray(pos, float).copy(), np.asarray(quat, float).copy()))

    def _entity(self, seconds: float) -> SceneEntity:
        pose = Pose(position=Vector3(x=0, y=0, z=0), orientation=Quaternion(x=0, y=0, z=0, w=1))
        color = Color(r=0.85, g=0.55, b=0.2, a=0.9)
        size = Vector3(x=self.size[0], y=self.size[1], z=self.size[2])
        entity = SceneEntity(timestamp=_timestamp(seconds), frame_id="object", id="object", frame_locked=True)
        if self.kind == "cylinder":
            entity.cylinders.append(CylinderPrimitive(pose=pose, size=size, bottom_scale=1, top_scale=1, color=color))
        else:
            entity.cubes.append(CubePrimitive(pose=pose, size=size, color=color))
        return entity

    def write(self, path: str | Path) -> None:
        with open(path, "wb") as stream:
            writer = Writer(stream)
            for i, seconds in enumerate(self.times):
                stamp = int(round(seconds * 1e9))
                tfs = FrameTransforms(transforms=[_transform(seconds, f, *self.poses[f][i]) for f in FRAMES])
                writer.write_message(TF_TOPIC, tfs, log_time=stamp, publish_time=stamp)
                if i == 0:
                    writer.write_message(SCENE_TOPIC, SceneUpdate(entities=[self._entity(seconds)]),
                                         log_time=stamp, publish_time=stamp)
            writer.finish()


def read_poses(path: str | Path) -> dict[str, np.ndarray]:
    """frame -> (T, 7) array of [x, y, z, qw, qx, qy, qz] read back from an episode log."""
    out: dict[str, list[list[float]]] = {f: [] for f in FRAMES}
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, _, _, message in reader.iter_decoded_messages(topics=[TF_TOPIC]):
            for tf in message.transforms:
                t, r = tf.translation, tf.rotation
                out[tf.child_frame_id].append([t.x, t.y, t.z, r.w, r.x, r.y, r.z])
    return {f: np.asarray(v) for f, v in out.items()}
