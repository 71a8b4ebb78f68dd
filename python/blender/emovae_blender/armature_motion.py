# An armature's action as emovae reads motions, and a generated motion back as an action.
#
# Out: Blender's own BVH exporter writes the armature's bones, rest pose and evaluated frames;
# emovae reads that file, so it sees the rig exactly as the exporter describes it.
# Back: the exporter's mapping inverted. For bone b with rest matrix R_b = T(h_b) S_b
# (bone.matrix_local: head h_b, orientation S_b, armature space), it writes the channels of
#   M_b = T(-h_b) A_p^-1 A_b T(h_b),  A = (pose matrix) R^-1   (A_p = I for a root),
# rotations as Euler angles in the joint's channel order, translation t_b = loc - (h_b - h_p)
# (loc - h_b for a root). With pose matrix P_b = P_p R_p^-1 R_b L_b (L_b the bone's local pose,
# matrix_basis, for bones that inherit their parent's transform), that is
#   L_b = S_b^-1 M_b S_b:  location S_b^-1 t_b, rotation S_b^-1 Q_b S_b,
# so each frame's channels give each bone's local pose on its own, parents aside.
import math
import os
import tempfile
import types

from mathutils import Euler, Matrix, Vector


def export_bvh(context, armature, frame_start, frame_end, path):
    """The armature's evaluated frames [frame_start, frame_end] as BVH at `path` (Blender's exporter)."""
    from io_anim_bvh import export_bvh as exporter
    exporter.write_armature(types.SimpleNamespace(object=armature, scene=context.scene), path, frame_start, frame_end)


def temporary_bvh():
    handle, path = tempfile.mkstemp(prefix="emovae_", suffix=".bvh")
    os.close(handle)
    return path


def _channel_rotation(names, values):
    """A BVH joint's rotation: the product of its axis rotations in channel order."""
    rotation = Matrix.Identity(3)
    for name, value in zip(names, values):
        rotation = rotation @ Matrix.Rotation(math.radians(value), 3, name[0])
    return rotation


def write_action(armature, motion, name, frame_start, progress=None):
    """A new action `name` on `armature` from `motion` (on the armature's exported skeleton), its
    first frame at `frame_start`; returns it. Every bone that the motion names is keyed at every
    frame (location where its joint has position channels, rotation in the bone's rotation mode)."""
    import bpy
    import numpy as np
    channels = np.asarray(motion.channels, dtype=np.float64)
    frames = channels.shape[0]
    bones = armature.data.bones
    action = bpy.data.actions.new(name)
    column = 0
    joints = list(zip(motion.skeleton.names, motion.skeleton.channel_order))
    for index, (joint, order) in enumerate(joints):
        first = column
        column += len(order)
        if joint not in bones:  # the exporter's root above several roots: no bone of its own
            continue
        bone, pose_bone = bones[joint], armature.pose.bones[joint]
        rest = bone.matrix_local.to_3x3().normalized()
        rest_inverse = rest.inverted()
        offset = bone.head_local - bone.parent.head_local if bone.parent else bone.head
        positions = [k for k, c in enumerate(order) if c.endswith("position")]
        rotations = [k for k, c in enumerate(order) if c.endswith("rotation")]
        mode = pose_bone.rotation_mode
        locations, values = [], []
        previous = None
        for f in range(frames):
            row = channels[f, first:first + len(order)]
            rotation = rest_inverse @ _channel_rotation([order[k] for k in rotations], [row[k] for k in rotations]) @ rest
            if positions:
                loc = Vector([row[next(k for k in positions if order[k][0] == axis)] for axis in "XYZ"])
                locations.append(rest_inverse @ (loc - offset))
            if mode == "QUATERNION":
                q = rotation.to_quaternion()
                if previous is not None and q.dot(previous) < 0:  # the same turn, the nearer sign
                    q.negate()
                previous = q
                values.append(tuple(q))
            elif mode == "AXIS_ANGLE":
                axis, angle = rotation.to_quaternion().to_axis_angle()
                values.append((angle, *axis))
            else:
                e = rotation.to_euler(mode, previous) if previous is not None else rotation.to_euler(mode)
                previous = e
                values.append(tuple(e))
        path = f'pose.bones["{bpy.utils.escape_identifier(joint)}"]'
        data_path = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}.get(mode, "rotation_euler")
        _key(action, f"{path}.{data_path}", values, frame_start, joint)
        if locations:
            _key(action, f"{path}.location", [tuple(v) for v in locations], frame_start, joint)
        if progress:
            progress((index + 1) / len(joints))
    return action


def _key(action, data_path, values, frame_start, group):
    """One F-curve per component of `values` (frames x components), a linear key at each frame."""
    import numpy as np
    values = np.asarray(values, dtype=np.float64)
    times = frame_start + np.arange(len(values), dtype=np.float64)
    for i in range(values.shape[1]):
        curve = action.fcurves.new(data_path, index=i, action_group=group)
        curve.keyframe_points.add(len(values))
        curve.keyframe_points.foreach_set("co", np.column_stack([times, values[:, i]]).ravel())
        curve.keyframe_points.foreach_set("interpolation", [1] * len(values))  # LINEAR: the frames as generated
        curve.update()
