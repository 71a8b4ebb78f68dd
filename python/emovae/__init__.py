"""emovae from Python: motions as numpy arrays, the data set, trained models, generation,
training and evaluation, bound to the same C++ library as the ``emovae`` command line (same
results, same error messages).

    import emovae
    m = emovae.load_model("study/model_seed1.safetensors")          # backend="auto"
    kick = emovae.read_bvh("dataset-1_kick_normal_001.bvh")
    sad = m.generate(kick, "dataset-1_walk_sad_001.bvh")             # emotion from the name
    sad.channels        # numpy float32 [frames, channels]
    sad.positions()     # numpy float32 [frames, joints, 3], forward kinematics
    sad.write_bvh("kick_sad.bvh")
    mine = m.generate("my_mixamo_walk.bvh", "dataset-1_walk_sad_001.bvh")  # any humanoid rig, back on it

Errors: ``emovae.Error`` (a RuntimeError) and its kinds ``BvhError``, ``DatasetError``,
``CheckpointError``, ``TrainingError``, ``JointMapError``; bad arguments raise ValueError or TypeError.
"""
import importlib.util as _importlib_util
import sys as _sys

# numpy is the interpreter's own where it has one; a python3 of the same version without it (a
# pyenv build, say) borrows the one of the interpreter this package was built for.
if _importlib_util.find_spec("numpy") is None:
    from . import _build

    if _build.NUMPY_SITE and _build.NUMPY_SITE not in _sys.path:
        _sys.path.append(_build.NUMPY_SITE)
    if _importlib_util.find_spec("numpy") is None:
        raise ImportError(
            "emovae needs numpy (Debian: apt-get install python3-numpy); this package was built for "
            + _build.PYTHON
        )

try:
    from ._emovae import (  # noqa: F401  (the package's API)
        BvhError,
        CheckpointError,
        Clip,
        Dataset,
        DatasetError,
        Error,
        JointMapError,
        Model,
        Motion,
        Skeleton,
        TrainingError,
        default_variant,
        emotion_names,
        evaluate,
        features,
        foot_skate,
        from_features,
        load_model,
        parse_bvh,
        read_bvh,
        retarget,
        train,
        variants,
    )
except ImportError as _error:
    from . import _build

    raise ImportError(
        f"emovae's extension module does not load in Python {_sys.version.split()[0]} ({_error}); it was built for "
        f"{_build.PYTHON}: run that interpreter, or rebuild (scripts/setup.sh) with this one"
    ) from _error

__all__ = [
    "BvhError", "CheckpointError", "Clip", "Dataset", "DatasetError", "Error", "JointMapError", "Model", "Motion",
    "Skeleton", "TrainingError", "default_variant", "emotion_names", "evaluate", "features", "foot_skate", "from_features",
    "load_model", "parse_bvh", "read_bvh", "retarget", "train", "variants",
]
