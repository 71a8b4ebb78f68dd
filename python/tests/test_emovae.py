"""The Python package against the command line: motions round-trip, bad files raise with the
command line's messages, and a model's generation through Python equals `emovae generate`'s BVH
on both backends. Tests that need the data set skip, saying so, without EMOVAE_DATA."""
import json
import math
import os
import re
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import emovae

EMOVAE = os.environ.get("EMOVAE_BINARY", "emovae")
DATA = os.environ.get("EMOVAE_DATA", "")
needs_data = pytest.mark.skipif(
    not DATA or not Path(DATA, "data").is_dir(), reason="EMOVAE_DATA is not set to the data set: skipped"
)
BACKENDS = ["cpu", "vulkan"]

# Hips with position and rotation channels, a chain of two joints with an end site, and a joint
# whose channels are in another order.
SMALL_BVH = """HIERARCHY
ROOT Hips
{
  OFFSET 0 90 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Head
    {
      OFFSET 0 20 0
      CHANNELS 3 Yrotation Xrotation Zrotation
      End Site
      {
        OFFSET 0 8 0
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
0 90 0 0 0 0 0 0 0 0 0 0
1.5 90.25 -2 10 -20 30 5 0 0 0 90 0
3 91 -4 179.5 -179.5 0.125 -45 12.5 7 1e-05 -0.3 2
"""


def run_cli(*args):
    return subprocess.run([EMOVAE, *map(str, args)], capture_output=True, text=True)


@pytest.fixture
def small(tmp_path):
    path = tmp_path / "small.bvh"
    path.write_text(SMALL_BVH)
    return path


def test_a_motion_reads_as_numpy_and_round_trips(small, tmp_path):
    m = emovae.read_bvh(small)
    assert m.frame_count == 3 and abs(m.frame_time - 0.0333333) < 1e-12
    assert isinstance(m.channels, np.ndarray) and m.channels.dtype == np.float32 and m.channels.shape == (3, 12)
    assert m.channels[2, 3] == np.float32(179.5) and m.channels[1, 0] == np.float32(1.5)
    s = m.skeleton
    assert s.names == ["Hips", "Spine", "Head"] and s.parents == [-1, 0, 1]
    assert s.offsets.shape == (3, 3) and s.offsets[2, 1] == 20.0
    assert s.channel_order[2] == ["Yrotation", "Xrotation", "Zrotation"]
    assert s.end_sites[2] == [0.0, 8.0, 0.0] and s.end_sites[0] is None
    out = tmp_path / "again.bvh"
    m.write_bvh(out)
    again = emovae.read_bvh(out)
    np.testing.assert_array_equal(again.channels, m.channels)
    assert again.skeleton.names == s.names and again.frame_time == m.frame_time
    # Values are kept exactly: writing the re-read motion gives the same bytes.
    out2 = tmp_path / "twice.bvh"
    again.write_bvh(out2)
    assert out2.read_bytes() == out.read_bytes()


def test_positions_are_forward_kinematics(small):
    p = emovae.read_bvh(small).positions()
    assert p.shape == (3, 3, 3) and p.dtype == np.float32
    # Frame 0 is a rest pose: the root at its position channels, the others straight up.
    np.testing.assert_allclose(p[0], [[0, 90, 0], [0, 100, 0], [0, 120, 0]], atol=1e-5)
    # Frame 1: the root moved, the spine rotated 5 degrees about Z (its first channel).
    np.testing.assert_allclose(p[1, 0], [1.5, 90.25, -2], atol=1e-5)
    assert abs(np.linalg.norm(p[1, 2] - p[1, 1]) - 20) < 1e-4  # bones keep their length


def test_features_and_their_inverse(small):
    m = emovae.read_bvh(small)
    f = emovae.features(m)
    assert f.shape == (3, 2 * 9) and np.array_equal(f, m.features())
    np.testing.assert_allclose(f[:, 0::2] ** 2 + f[:, 1::2] ** 2, 1, atol=1e-6)  # (cos, sin) pairs
    back = emovae.from_features(f, m)
    rotations = [c for j, order in enumerate(m.skeleton.channel_order) for c in range(len(order)) if "rotation" in order[c]]
    assert len(rotations) == 9
    diff = (back.channels - m.channels + 180) % 360 - 180  # on the circle
    assert np.abs(diff).max() < 1e-3
    with pytest.raises(ValueError, match=r"\[frames, 18\]"):
        emovae.from_features(np.zeros((3, 5), np.float32), m)


def test_a_motion_from_numpy(small, tmp_path):
    m = emovae.read_bvh(small)
    made = emovae.Motion(m.skeleton, np.zeros((5, 12)), 0.05)
    assert made.frame_count == 5 and made.duration == pytest.approx(0.25)
    made.channels = np.ones((2, 12), np.float32)
    assert made.frame_count == 2 and made.channels[1, 11] == 1
    with pytest.raises(ValueError, match="frames, 12"):
        made.channels = np.ones((2, 11))
    with pytest.raises(ValueError, match="not finite"):
        made.channels = np.full((2, 12), np.nan)


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda t: t.replace("Frames: 3", "Frames: 4"), r":2[0-9]: "),  # a frame missing: named by line
        (lambda t: t.replace("CHANNELS 3 Yrotation", "CHANNELS 3 Wrotation"), r":13: "),
        (lambda t: t[: t.index("MOTION")], r"MOTION"),
    ],
)
def test_a_bad_file_raises_what_the_command_line_prints(small, damage, message):
    small.write_text(damage(SMALL_BVH))
    with pytest.raises(emovae.BvhError, match=message) as caught:
        emovae.read_bvh(small)
    assert str(small) in str(caught.value)
    cli = run_cli("view", "--bvh", small, "--out", small.with_suffix(".html"))
    assert cli.returncode == 1
    assert cli.stderr.strip() == "emovae: " + str(caught.value)


def test_a_missing_file_raises(tmp_path):
    with pytest.raises(emovae.Error, match="missing.bvh"):
        emovae.read_bvh(tmp_path / "missing.bvh")


def test_pip_installs_the_package_offline(tmp_path, small):
    """`pip install .` into a virtual environment, with no package index: the installed package
    reads a BVH file as the build's does."""
    root = Path(__file__).resolve().parents[2]
    venv = tmp_path / "venv"
    made = subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], capture_output=True, text=True)
    if made.returncode != 0:
        pytest.skip("no venv module (Debian: python3-venv): " + made.stderr.strip()[-200:])
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-index", "--no-cache-dir", str(root)],
                         capture_output=True, text=True)
    assert pip.returncode == 0, pip.stdout[-2000:] + pip.stderr[-2000:]
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    shown = subprocess.run([str(venv / "bin" / "python"), "-c",
                            "import emovae, sys; m = emovae.read_bvh(sys.argv[1]); print(emovae.__file__, m.channels.shape)",
                            str(small)], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert shown.returncode == 0, shown.stderr
    assert str(venv) in shown.stdout and "(3, 12)" in shown.stdout


# --- with the data set: a model trained for one epoch -------------------------------------

@pytest.fixture(scope="module")
def model_path(tmp_path_factory):
    if not DATA or not Path(DATA, "data").is_dir():
        pytest.skip("EMOVAE_DATA is not set to the data set: skipped")
    path = tmp_path_factory.mktemp("model") / "m.safetensors"
    seen = []
    records = emovae.train(path, epochs=1, batch=256, seed=3, backend="cpu", progress=seen.append)
    assert [r["epoch"] for r in records] == [1] and seen == records
    assert math.isfinite(records[0]["loss"]) and records[0]["pairs_per_second"] > 0
    return path


@needs_data
def test_train_takes_the_command_lines_settings(model_path, tmp_path):
    out = tmp_path / "paper.safetensors"
    emovae.train(out, variant="paper", epochs=1, mixed_weight=0.5, window=3, backend="cpu")
    config = emovae.load_model(out, backend="cpu").config
    assert config["objective"] == "paper" and config["mixed_weight"] == 0.5 and config["window"] == 3
    assert config["residual"] is False
    # The window critic's weight, on the default (residual) model; refused where it cannot read frames.
    critic = tmp_path / "critic.safetensors"
    records = emovae.train(critic, epochs=1, critic_weight=0.05, critic_input="change", backend="cpu")
    assert emovae.load_model(critic, backend="cpu").config["critic_weight"] == pytest.approx(0.05)
    assert emovae.load_model(critic, backend="cpu").config["critic_input"] == "change"
    assert len(records[0]["terms"]) == 6  # the five of weak pairs and the critic's
    # An adversarial critic trains beside the model: its error is a seventh term, its weights are
    # in the checkpoint; it reads frames only.
    adversary = tmp_path / "adversary.safetensors"
    records = emovae.train(adversary, epochs=1, critic_weight=0.05, critic_training="adversarial", backend="cpu")
    assert emovae.load_model(adversary, backend="cpu").config["critic_training"] == "adversarial"
    assert len(records[0]["terms"]) == 7
    with pytest.raises(ValueError, match="an adversarial critic reads frames"):
        emovae.train(tmp_path / "z.safetensors", critic_weight=0.05, critic_input="change",
                     critic_training="adversarial", epochs=1, backend="cpu")
    with pytest.raises(ValueError, match="a critic needs the residual decoder"):
        emovae.train(tmp_path / "y.safetensors", variant="paper", critic_weight=0.05, epochs=1, backend="cpu")
    # Resuming a checkpoint of another model is refused, naming the setting.
    with pytest.raises(emovae.CheckpointError, match="differs in"):
        emovae.train(model_path, variant="paper", epochs=2, backend="cpu")
    with pytest.raises(ValueError, match="unknown objective|expected"):
        emovae.train(tmp_path / "x.safetensors", objective="best", epochs=1, backend="cpu")


@needs_data
def test_a_temporal_model_trains_and_generates_from_a_label(tmp_path):
    out = tmp_path / "temporal.safetensors"
    records = emovae.train(out, variant="temporal", epochs=1, cycle_weight=0.5, smooth_weight=2.0, backend="cpu")
    assert len(records[0]["terms"]) == 4  # recon, transfer, cycle, smooth
    m = emovae.load_model(out, backend="cpu")
    assert m.config["kind"] == "temporal"
    assert m.config["cycle_weight"] == pytest.approx(0.5) and m.config["smooth_weight"] == pytest.approx(2.0)
    kick = emovae.read_bvh(clip("kick_normal_001"))
    sad = m.generate(kick, clip("walk_sad_001"))  # the style clip gives the label; its frames are not read
    assert sad.channels.shape == kick.channels.shape
    assert not np.array_equal(sad.channels, kick.channels)
    np.testing.assert_array_equal(m.generate(kick, clip("walk_angry_001"), emotion="sad").channels, sad.channels)
    with pytest.raises(ValueError, match="temporal model's critic reads its generated clips"):
        emovae.train(tmp_path / "p.safetensors", variant="temporal", critic_weight=0.1, critic_input="pairs", epochs=1,
                     backend="cpu")


@needs_data
def test_a_style_code_model_trains_and_generates_from_a_clip_or_an_emotion(tmp_path):
    out = tmp_path / "style_code.safetensors"
    records = emovae.train(out, variant="style-code", epochs=1, batch=2048, backend="cpu")
    # recon, classify, style_code, style_class, content, cycle, smooth, adversary, critic, penalty
    assert len(records[0]["terms"]) == 10
    m = emovae.load_model(out, backend="cpu")
    assert m.config["kind"] == "style-code"
    kick = emovae.read_bvh(clip("kick_normal_001"))
    from_clip = m.generate(kick, clip("walk_sad_001"))  # the style clip's code
    assert from_clip.channels.shape == kick.channels.shape
    assert not np.array_equal(from_clip.channels, kick.channels)
    from_emotion = m.generate(kick, emotion="sad")  # sad's mean code, stored in the checkpoint
    assert not np.array_equal(from_emotion.channels, kick.channels)
    assert not np.array_equal(from_emotion.channels, from_clip.channels)


@needs_data
def test_a_model_of_another_data_sets_styles(model_path, tmp_path):
    assert emovae.load_model(model_path, backend="cpu").styles == emovae.emotion_names()  # Bandai-Namco-1's default
    subset = Path(DATA).parent / "bandai-namco-2-subset"
    if not (subset / "data").is_dir():
        pytest.skip(f"no Bandai-Namco-2 subset beside the data set ({subset}): skipped")
    out = tmp_path / "bn2.safetensors"
    emovae.train(out, data=str(subset), styles=["elderly", "youthful"], epochs=1, backend="cpu")
    m = emovae.load_model(out, backend="cpu")
    assert m.styles == ["normal", "elderly", "youthful"] and m.config["styles"] == m.styles
    walk, run = subset / "data" / "dataset-2_walk_normal_001.bvh", subset / "data" / "dataset-2_run_elderly_001.bvh"
    assert m.generate(walk, run).frame_count == emovae.read_bvh(walk).frame_count
    with pytest.raises(emovae.Error, match="style 'active', which the model was not trained on: it is conditioned on "
                                            "elderly, youthful"):
        m.generate(walk, subset / "data" / "dataset-2_run_active_001.bvh")
    with pytest.raises(emovae.Error, match="unknown style 'sad'"):
        m.generate(walk, run, emotion="sad")
    with pytest.raises(emovae.DatasetError, match="style 'sad' is not a style of the data set"):
        emovae.train(tmp_path / "no.safetensors", data=str(subset), styles=["sad"], epochs=1, backend="cpu")
    assert not (tmp_path / "no.safetensors").exists()


def clip(name):
    return Path(DATA, "data", f"dataset-1_{name}.bvh")


@needs_data
def test_the_data_set(model_path):
    d = emovae.Dataset(DATA)
    assert len(d) == 174 and "kick" in d.contents and "normal" in d.styles
    sad = d.select(["sad"], ["walk"])
    assert sad and all(c.style == "sad" and c.content == "walk" for c in sad)
    assert d[0].load().frame_count > 0


@needs_data
@pytest.mark.parametrize("backend", BACKENDS)
def test_generation_equals_the_command_line(model_path, backend, tmp_path):
    m = emovae.load_model(model_path, backend=backend)
    assert m.config["residual"] is True and m.config["gain"] == pytest.approx(1.25)
    assert m.epochs == 1 and backend in ("cpu", "vulkan")
    content, style = clip("kick_normal_001"), clip("walk_sad_001")
    out = tmp_path / "kick_sad.bvh"
    cli = run_cli("generate", "--model", model_path, "--content", content, "--style", style, "--out", out, "--backend", backend)
    assert cli.returncode == 0, cli.stderr
    from_cli = emovae.read_bvh(out)
    ours = m.generate(content, style)
    np.testing.assert_array_equal(ours.channels, from_cli.channels)
    # The same file, byte for byte.
    ours.write_bvh(tmp_path / "ours.bvh")
    assert (tmp_path / "ours.bvh").read_bytes() == out.read_bytes()
    # Motions in memory give the same; the emotion must then be named.
    kick, walk = emovae.read_bvh(content), emovae.read_bvh(style)
    np.testing.assert_array_equal(m.generate(kick, walk, emotion="sad").channels, ours.channels)
    with pytest.raises(ValueError, match="emotion="):
        m.generate(kick, walk)
    # Many pairs in one pass: each equals its own call.
    many = m.generate_many([(content, style), {"content": kick, "style": clip("walk_happy_001"), "emotion": "happy",
                                               "alpha": 0.5}])
    np.testing.assert_array_equal(many[0].channels, ours.channels)
    np.testing.assert_array_equal(many[1].channels, m.generate(content, clip("walk_happy_001"), alpha=0.5).channels)
    assert not np.array_equal(many[1].channels, ours.channels)
    # An emotion alone, from the model file: the command line's bytes, in one call or many.
    out = tmp_path / "kick_sad_alone.bvh"
    cli = run_cli("generate", "--model", model_path, "--content", content, "--emotion", "sad", "--out", out, "--backend", backend)
    assert cli.returncode == 0, cli.stderr
    alone = m.generate(content, emotion="sad")
    alone.write_bvh(tmp_path / "alone.bvh")
    assert (tmp_path / "alone.bvh").read_bytes() == out.read_bytes()
    assert not np.array_equal(alone.channels, ours.channels)  # not the style clip's statistics
    # It moves the kick about as much as the data set's sad takes do as style clips (the issue's
    # bar: 0.5-2 times their mean change of the joint angles).
    def change(generated):
        rotations = [i for i, name in enumerate(c for order in kick.skeleton.channel_order for c in order)
                     if name.endswith("rotation")]
        d = (generated.channels[:, rotations] - kick.channels[:, rotations] + 180) % 360 - 180
        return np.abs(d).mean()
    sad_takes = sorted(Path(DATA, "data").glob("dataset-1_*_sad_*.bvh"))
    assert len(sad_takes) > 5
    by_clips = np.mean([change(m.generate(kick, take, emotion="sad")) for take in sad_takes])
    assert 0.5 * by_clips <= change(alone) <= 2 * by_clips, (change(alone), by_clips)
    np.testing.assert_array_equal(m.generate_many([(kick, None, "sad"), {"content": kick, "emotion": "sad"}])[1].channels,
                                  alone.channels)
    with pytest.raises(ValueError, match="needs content and style, or content and emotion"):
        m.generate_many([{"content": kick}])
    with pytest.raises(ValueError, match="give emotion="):
        m.generate(kick)
    with pytest.raises(emovae.Error, match="unknown style 'joyful'"):
        m.generate(kick, emotion="joyful")


def rotation_matrices(m):
    """Each joint's local rotation at each frame, [joints with rotations][frames, 3, 3]."""
    def turn(axis, a):
        c, s = np.cos(a), np.sin(a)
        r = np.zeros((len(a), 3, 3))
        r[:, 0, 0] = r[:, 1, 1] = r[:, 2, 2] = 1
        i, j = {"X": (1, 2), "Y": (2, 0), "Z": (0, 1)}[axis]
        r[:, i, i], r[:, j, j], r[:, i, j], r[:, j, i] = c, c, -s, s
        return r
    ch, col, out = np.asarray(m.channels), 0, []
    for order in m.skeleton.channel_order:
        r = None
        for name in order:
            if name.endswith("rotation"):
                t = turn(name[0], np.radians(ch[:, col]))
                r = t if r is None else r @ t
            col += 1
        if r is not None:
            out.append(r)
    return out


def angle_between(a, b):
    """Per frame, the largest angle between one joint's rotations in a and in b (degrees)."""
    rel = [np.einsum("fji,fjk->fik", x, y) for x, y in zip(a, b)]
    return np.max([np.degrees(np.arccos(np.clip((np.trace(r, axis1=1, axis2=2) - 1) / 2, -1, 1))) for r in rel], axis=0)


def frame_turns(m):
    """Per step from a frame to the next, the largest turn of any joint (degrees)."""
    r = rotation_matrices(m)
    return angle_between([x[:-1] for x in r], [x[1:] for x in r])


@needs_data
@pytest.mark.parametrize("backend", BACKENDS)
def test_emotion_along_the_clip(model_path, backend, tmp_path):
    m = emovae.load_model(model_path, backend=backend)
    content = clip("kick_normal_001")
    kick = emovae.read_bvh(content)
    end = (kick.frame_count - 1) * kick.frame_time
    # One key is the plain emotion, byte for byte, on the command line and in Python.
    outs = {}
    for name, emotion in (("plain", "sad"), ("key", "sad@0")):
        outs[name] = tmp_path / f"{name}.bvh"
        cli = run_cli("generate", "--model", model_path, "--content", content, "--emotion", emotion, "--out", outs[name],
                      "--backend", backend)
        assert cli.returncode == 0, cli.stderr
    assert outs["key"].read_bytes() == outs["plain"].read_bytes()
    m.generate(content, emotion=[(0.0, "sad")]).write_bvh(tmp_path / "python.bvh")
    assert (tmp_path / "python.bvh").read_bytes() == outs["plain"].read_bytes()
    sad, happy = emovae.read_bvh(outs["plain"]), m.generate(kick, emotion="happy")
    # normal, then sad at the end: it starts as the content and ends as sad does. The feet, when
    # kept, hold each planted foot at its contact span's mean offset, which the frames after the
    # first move: the first frame is the content's without them (the trained default, with them:
    # 0.03° on this kick, docs/results.md).
    calm = m.generate(kick, emotion=[(0.0, "normal"), (end, "sad")])
    assert angle_between(rotation_matrices(calm), rotation_matrices(sad))[-1] <= 0.5
    np.testing.assert_array_equal(m.generate(kick, emotion=f"normal@0,sad@{end}").channels, calm.channels)
    loose = m.generate(kick, emotion=[(0.0, "normal"), (end, "sad")], foot_contact=False)
    assert angle_between(rotation_matrices(loose), rotation_matrices(kick))[0] <= 0.1
    sad_loose = m.generate(kick, emotion="sad", foot_contact=False)
    assert angle_between(rotation_matrices(loose), rotation_matrices(sad_loose))[-1] <= 0.5
    np.testing.assert_array_equal(m.generate(kick, emotion="normal").channels,  # normal alone: the content as it is
                                  m.generate(kick, emotion="sad", gain=0).channels)
    # Sad, then happy over one second: before and after, each emotion's own frames (the feet,
    # kept over the whole clip, move them by a fraction of a degree); in between, no frame turns
    # further than the two emotions' own turns there plus the blend's own rate (their largest
    # difference over the transition's span, per frame), plus 1° for a decoder that is not linear
    # in its conditioning and the feet's correction.
    for name in ("kick_normal_001", "walk_normal_001"):
        c = emovae.read_bvh(clip(name))
        s, h = m.generate(c, emotion="sad"), m.generate(c, emotion="happy")
        t0 = (c.frame_count - 1) * c.frame_time / 3
        along = m.generate(c, emotion=[(t0, "sad"), (t0 + 1.0, "happy")])
        f0, f1 = int(t0 / c.frame_time), int(np.ceil((t0 + 1.0) / c.frame_time))
        ra, rs, rh = rotation_matrices(along), rotation_matrices(s), rotation_matrices(h)
        assert angle_between(ra, rs)[:f0 + 1].max() <= 1.0 and angle_between(ra, rh)[f1:].max() <= 1.0
        rate = angle_between(rs, rh)[f0:f1 + 1].max() * c.frame_time / 1.0
        excess = frame_turns(along) - np.maximum(frame_turns(s), frame_turns(h))
        assert excess[f0:f1].max() <= rate + 1.0, (name, excess[f0:f1].max(), rate)
    # Intensities, per-frame weights over the styles, and style clips along the clip.
    assert not np.array_equal(m.generate(kick, emotion=[(0.0, "sad", 2.0)]).channels, sad.channels)
    weights = np.zeros((kick.frame_count, len(m.styles)), np.float32)
    weights[:, m.styles.index("sad")] = 1
    np.testing.assert_array_equal(m.generate(kick, emotion=weights).channels, sad.channels)
    walk_sad, walk_happy = clip("walk_sad_001"), clip("walk_happy_001")
    by_clips = m.generate(kick, style=[(0.0, walk_sad), (2.0, walk_happy)])
    cli = run_cli("generate", "--model", model_path, "--content", content, "--style", f"{walk_sad}@0,{walk_happy}@2",
                  "--out", tmp_path / "clips.bvh", "--backend", backend)
    assert cli.returncode == 0, cli.stderr
    np.testing.assert_array_equal(emovae.read_bvh(tmp_path / "clips.bvh").channels, by_clips.channels)
    np.testing.assert_array_equal(m.generate(kick, style=[(0.0, walk_sad)]).channels, m.generate(kick, walk_sad).channels)
    # Refused by name, alike on the command line and in Python.
    for track, words in (("sad@2,happy@1", "keys go in time order"), ("sad@0,joyful@1", "unknown style 'joyful'"),
                         ("sad@-1", "expected a time of 0 s or more"), ("sad*11@0", "expected an intensity in [0, 10]"),
                         ("sad*-0.5@0", "expected an intensity in [0, 10]")):
        cli = run_cli("generate", "--model", model_path, "--content", content, "--emotion", track, "--out",
                      tmp_path / "refused.bvh", "--backend", backend)
        assert cli.returncode != 0 and words in cli.stderr, cli.stderr
        assert not (tmp_path / "refused.bvh").exists()
        with pytest.raises(emovae.Error, match=re.escape(words)):
            m.generate(kick, emotion=track)
        keys = [(float(k.split("@")[1]), k.split("@")[0].split("*")[0]) + ((float(k.split("*")[1].split("@")[0]),)
                                                                         if "*" in k else ()) for k in track.split(",")]
        with pytest.raises(emovae.Error, match=re.escape(words)):
            m.generate(kick, emotion=keys)
    with pytest.raises(ValueError, match=re.escape("emotion weights: expected an array of")):
        m.generate(kick, emotion=weights[:10])
    with pytest.raises(ValueError, match="expected a key"):
        m.generate(kick, emotion=[(0.0,)])
    with pytest.raises(ValueError, match="the neutral style 'normal' is the content as it is: it takes no intensity"):
        m.generate(kick, emotion=[(0.0, "normal", 0.5), (1.0, "sad")])


@needs_data
def test_feet_stay_planted_unless_told_otherwise(model_path, tmp_path):
    m = emovae.load_model(model_path, backend="cpu")
    walk = emovae.read_bvh(clip("walk_normal_001"))
    kept = m.generate(walk, clip("walk_sad_001"), emotion="sad")
    on_path = m.generate(walk, clip("walk_sad_001"), emotion="sad", foot_contact=False)
    # Kept: a planted foot moves as the content's does (the bar: 1.5 times); the root
    # path is the generated legs', not the content's.
    assert emovae.foot_skate(kept, walk) <= 1.5 * emovae.foot_skate(walk)
    assert not np.array_equal(kept.channels[:, 6:9], walk.channels[:, 6:9])  # the hips' position channels
    # Not kept: the content's root path exactly, as before.
    np.testing.assert_array_equal(on_path.channels[:, 6:9], walk.channels[:, 6:9])
    # At gain 0 the model changes nothing: kept or not, the clip is the content but for the
    # float32 rounding of its features (the feet add nothing to it).
    still = m.generate(walk, clip("walk_sad_001"), emotion="sad", gain=0)
    np.testing.assert_array_equal(still.channels, m.generate(walk, clip("walk_sad_001"), emotion="sad", gain=0,
                                                             foot_contact=False).channels)
    assert np.abs(still.positions() - walk.positions()).max() < 1e-4  # cm
    many = m.generate_many([(walk, clip("walk_sad_001"), "sad")], foot_contact=False)
    np.testing.assert_array_equal(many[0].channels, on_path.channels)
    # The command line's --no-foot-contact writes the same bytes.
    out = tmp_path / "on_path.bvh"
    cli = run_cli("generate", "--model", model_path, "--content", clip("walk_normal_001"), "--style", clip("walk_sad_001"),
                  "--out", out, "--backend", "cpu", "--no-foot-contact")
    assert cli.returncode == 0, cli.stderr
    on_path.write_bvh(tmp_path / "ours.bvh")
    assert (tmp_path / "ours.bvh").read_bytes() == out.read_bytes()
    # foot_skate's refusals: a content of another length, a skeleton without legs.
    with pytest.raises(ValueError, match="content: expected a Motion of the clip's skeleton and length"):
        emovae.foot_skate(kept, emovae.read_bvh(clip("walk_sad_001")))
    small = emovae.parse_bvh(SMALL_BVH)
    with pytest.raises(emovae.JointMapError):
        emovae.foot_skate(small)


@needs_data
def test_the_backends_agree(model_path):
    content, style = clip("kick_normal_001"), clip("walk_sad_001")
    a = emovae.load_model(model_path, backend="cpu").generate(content, style)
    b = emovae.load_model(model_path, backend="vulkan").generate(content, style)
    diff = (a.channels - b.channels + 180) % 360 - 180
    assert np.abs(diff).max() < 0.05  # degrees: float32 sums in another order (generation_test's bound)


@needs_data
def test_errors_name_what_is_wrong(model_path, tmp_path):
    m = emovae.load_model(model_path, backend="cpu")
    with pytest.raises(emovae.Error, match="field emotion: unknown style 'joyful'"):
        m.generate(clip("kick_normal_001"), clip("walk_sad_001"), emotion="joyful")
    with pytest.raises(emovae.Error, match="no such file"):
        m.generate(tmp_path / "nothing.bvh", clip("walk_sad_001"))
    with pytest.raises(emovae.Error, match="no such file"):
        emovae.load_model(tmp_path / "nothing.safetensors")


def poison(path, out, tensor):
    """A copy of a safetensors checkpoint with a NaN as the first value of `tensor`."""
    raw = bytearray(Path(path).read_bytes())
    (length,) = struct.unpack_from("<Q", raw, 0)
    header = json.loads(raw[8 : 8 + length])
    begin = header[tensor]["data_offsets"][0]
    struct.pack_into("<f", raw, 8 + length + begin, float("nan"))
    Path(out).write_bytes(bytes(raw))


@needs_data
def test_a_non_finite_weight_is_refused_naming_the_tensor(model_path, tmp_path):
    bad = tmp_path / "nan.safetensors"
    poison(model_path, bad, "decoder.fc0.weight")
    with pytest.raises(emovae.CheckpointError, match="tensor 'decoder.fc0.weight' holds a non-finite value"):
        emovae.load_model(bad, backend="cpu")
    out = tmp_path / "x.bvh"
    cli = run_cli("generate", "--model", bad, "--content", clip("kick_normal_001"), "--style", clip("walk_sad_001"),
                  "--out", out)
    assert cli.returncode == 1 and "decoder.fc0.weight" in cli.stderr and not out.exists()


@needs_data
def test_evaluate_writes_the_command_lines_tables(model_path, tmp_path):
    evaluator = tmp_path / "evaluator.safetensors"
    emovae.train(evaluator, evaluator=True, epochs=1, backend="cpu")
    stages = []
    report = emovae.evaluate([model_path], evaluator, out_dir=tmp_path / "ours", backend="cpu", progress=stages.append)
    assert stages[0] == "reading and describing the real clips" and str(model_path) in stages[1] and len(stages) == 3
    assert report.startswith("# Results (1 seed") and "| generated | 1 |" in report
    cli = run_cli("evaluate", "--model", model_path, "--evaluator", evaluator, "--out-dir", tmp_path / "cli", "--backend", "cpu")
    assert cli.returncode == 0, cli.stderr
    for table in ("results.csv", "fid.csv", "recognition.csv", "report.md"):
        assert (tmp_path / "ours" / table).read_bytes() == (tmp_path / "cli" / table).read_bytes(), table
    with pytest.raises(emovae.Error, match="evaluator"):
        emovae.evaluate([model_path], model_path, out_dir=tmp_path / "wrong", backend="cpu")


CAPTURES = Path(__file__).resolve().parents[2].parent / "shared" / "datasets" / "other-skeletons"


@needs_data
def test_a_capture_on_another_skeleton_comes_back_on_it(model_path, tmp_path):
    if not (CAPTURES / "mixamo_freebvh.bvh").is_file():
        pytest.skip(f"no captures of other skeletons at {CAPTURES}: skipped")
    m = emovae.load_model(model_path, backend="cpu")
    mixamo = emovae.read_bvh(CAPTURES / "mixamo_freebvh.bvh")
    sad = m.generate(mixamo, clip("walk_sad_001"))
    assert sad.skeleton.names == mixamo.skeleton.names and sad.skeleton.channel_order == mixamo.skeleton.channel_order
    assert sad.frame_count == 69 and np.isfinite(sad.channels).all()
    # Fingers and eyes are kept as they were; the body changes.
    kept = [i for i, n in enumerate(mixamo.skeleton.names) if "Hand" in n and n[-1].isdigit()]
    columns = np.cumsum([0] + [len(c) for c in mixamo.skeleton.channel_order])
    for i in kept:
        np.testing.assert_array_equal(sad.channels[:, columns[i]:columns[i + 1]], mixamo.channels[:, columns[i]:columns[i + 1]])
    assert not np.array_equal(sad.channels, mixamo.channels)
    # The command line writes the same file.
    out = tmp_path / "sad.bvh"
    cli = run_cli("generate", "--model", model_path, "--content", CAPTURES / "mixamo_freebvh.bvh", "--style",
                  clip("walk_sad_001"), "--out", out, "--backend", "cpu")
    assert cli.returncode == 0 and "joint map (Mixamo, built in)" in cli.stderr, cli.stderr
    sad.write_bvh(tmp_path / "ours.bvh")
    assert (tmp_path / "ours.bvh").read_bytes() == out.read_bytes()
    # Retargeting by itself: onto the model's skeleton (its rig) and onto Mixamo's.
    rig = m.rig
    assert rig.frame_count == 1 and len(rig.skeleton) == 22
    on_model = emovae.retarget(mixamo, rig)
    assert len(on_model.skeleton) == 22 and on_model.frame_count == 69
    walk = emovae.read_bvh(clip("walk_normal_001"))
    on_mixamo = emovae.retarget(walk, mixamo.skeleton)
    assert on_mixamo.skeleton.names == mixamo.skeleton.names and on_mixamo.frame_count == walk.frame_count
    # A map file that leaves a limb out is refused, naming the joint.
    bad = tmp_path / "map.json"
    bad.write_text(json.dumps({"Hips": "mixamorig:Hips"}))
    with pytest.raises(emovae.JointMapError, match="the model's joint 'Spine' .* is neither mapped nor named missing"):
        m.generate(mixamo, clip("walk_sad_001"), joint_map=bad)
    with pytest.raises(emovae.JointMapError, match="neither mapped nor named missing"):
        emovae.retarget(mixamo, rig, joint_map=bad)
    with pytest.raises(TypeError, match="target: expected a Skeleton or a Motion"):
        emovae.retarget(mixamo, "rig.bvh")
    # Bandai-Namco's rest pose is no pose (every bone along its parent's x axis): its skeleton
    # alone cannot be the reference, a Motion of it can.
    with pytest.raises(ValueError, match="rest pose does not stand upright"):
        emovae.retarget(mixamo, rig.skeleton)
    # A frame time the resampling cannot use is refused where it is set.
    with pytest.raises(ValueError, match="frame_time: expected seconds > 0"):
        mixamo.frame_time = 0.0


@needs_data
def test_gain_and_alpha_are_checked_as_on_the_command_line(model_path):
    m = emovae.load_model(model_path, backend="cpu")
    for gain in (float("nan"), 1e6, -1.0):
        with pytest.raises(ValueError, match=r"gain must lie in \[0, 10\]"):
            m.generate(clip("kick_normal_001"), clip("walk_sad_001"), gain=gain)
    with pytest.raises(ValueError, match=r"alpha must lie in \[0, 1\]"):
        m.generate(clip("kick_normal_001"), clip("walk_sad_001"), alpha=float("nan"))


def test_out_of_range_training_settings_are_refused_before_loading(tmp_path):
    for settings, message in (({"learning_rate": float("nan")}, r"learning rate \(--lr, learning_rate\) must lie in \(0, 1\]"),
                              ({"beta": -1.0}, r"KL weight"), ({"mixed_weight": float("inf")}, r"mixed term's weight"),
                              ({"penalty_gamma": 200.0}, r"R1 weight \(--penalty-gamma, penalty_gamma\) must lie in \[0, 100\]")):
        with pytest.raises(ValueError, match=message):
            emovae.train(tmp_path / "x.safetensors", data=str(tmp_path / "no-data-set"), epochs=1, **settings)
    assert not (tmp_path / "x.safetensors").exists()
