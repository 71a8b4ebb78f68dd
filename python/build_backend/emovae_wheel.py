"""The PEP 517 backend of `pip install .`: a wheel of the package that CMake builds into
build/python/emovae (scripts/setup.sh), with no build requirement, so that pip needs no package
index. The wheel is for the Python version that build was made for; numpy is not declared (pip
would fetch it): the package takes the interpreter's numpy, or borrows the build interpreter's
(emovae/__init__.py)."""
import base64
import hashlib
import os
import re
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUILT = ROOT / "build" / "python" / "emovae"


def _version():
    match = re.search(r"project\(emovae VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text())
    return match.group(1)


def _built_package():
    """build/python/emovae, brought up to date by CMake when the build folder exists."""
    if not (ROOT / "build" / "CMakeCache.txt").exists():
        raise RuntimeError(f"{ROOT / 'build'} is not configured: run scripts/setup.sh first (it installs what the build needs)")
    subprocess.run(["cmake", "--build", str(ROOT / "build"), "--target", "_emovae"], check=True)
    modules = sorted(BUILT.glob("_emovae.cpython-*.so"))
    if not modules:
        raise RuntimeError(f"{BUILT}: no extension module was built")
    tag = re.match(r"_emovae\.cpython-(\d+)-", modules[0].name).group(1)
    if tag != f"{sys.version_info.major}{sys.version_info.minor}":
        raise RuntimeError(
            f"the build is for CPython {tag[0]}.{tag[1:]}, this pip runs {sys.version.split()[0]}: "
            "install with that Python's pip, or rebuild for this one"
        )
    return modules[0], tag


def get_requires_for_build_wheel(config_settings=None):
    return []


def _metadata(version):
    return (
        "Metadata-Version: 2.1\nName: emovae\nVersion: " + version + "\n"
        "Summary: Emotional motion style transfer with a VAE on Vulkan, with an Eigen reference\n"
        "License: see the repository\n"
    )


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    info = Path(metadata_directory) / f"emovae-{_version()}.dist-info"
    info.mkdir(parents=True, exist_ok=True)
    (info / "METADATA").write_text(_metadata(_version()))
    return info.name


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    module, tag = _built_package()
    version = _version()
    platform = "linux_" + os.uname().machine
    name = f"emovae-{version}-cp{tag}-cp{tag}-{platform}.whl"
    info = f"emovae-{version}.dist-info"
    files = {f"emovae/{p.name}": p.read_bytes() for p in sorted(BUILT.iterdir()) if p.is_file()}
    files[f"{info}/METADATA"] = _metadata(version).encode()
    files[f"{info}/WHEEL"] = (
        f"Wheel-Version: 1.0\nGenerator: emovae_wheel\nRoot-Is-Purelib: false\nTag: cp{tag}-cp{tag}-{platform}\n"
    ).encode()
    record = []
    for path, data in files.items():
        digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        record.append(f"{path},sha256={digest},{len(data)}")
    record.append(f"{info}/RECORD,,")
    files[f"{info}/RECORD"] = ("\n".join(record) + "\n").encode()
    target = Path(wheel_directory) / name
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as wheel:
        for path, data in files.items():
            wheel.writestr(path, data)
    return name
