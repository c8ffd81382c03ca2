"""Reading a URDF into an MjSpec, its mesh paths resolved as the URDF gives them.

MuJoCo's URDF importer discards visuals, fuses fixed links, and by default
strips every mesh path to its file name, names each mesh by that file name
and shares one mesh between files of the same name: the two ``base_link.STL``
of example-robot-data's Talos (``meshes/torso/`` and ``meshes/gripper/``)
become one. Here, before MuJoCo reads the file,

- every ``<mesh filename=…>`` is resolved to an absolute path:
  ``package://<package>/<path>`` inside the package's folder (the spec file's
  ``packages`` mapping, else the nearest folder above the URDF named like the
  package, as a ROS workspace or example-robot-data's share tree lays it out),
  ``file://<path>`` and absolute paths as they are, and a relative path
  against ``meshdir`` (default: the URDF's own folder);
- each mesh is named by its file's stem, as MuJoCo would, unless another file
  has the same stem: then each of those is named by its path below their
  common folder (``torso_base_link``, ``gripper_base_link``);
- a ``<mujoco><compiler discardvisual="false" fusestatic="false"
  strippath="false"/></mujoco>`` block replaces the URDF's own, so the visual
  meshes and every link (and so the URDF's frames, by name) survive.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from pathlib import Path
from xml.sax.saxutils import quoteattr

import mujoco

from poise.errors import SpecError

#: A ``<mesh …>`` element's ``filename`` attribute: group 1 up to the value's quote, 2 the value.
_MESH_FILE = re.compile(r"""(<mesh\b[^>]*?\bfilename\s*=\s*)(["'])(.*?)\2""", re.DOTALL)
_COMPILER = '<mujoco><compiler discardvisual="false" fusestatic="false" strippath="false"/></mujoco>'


def _package_dir(package: str, urdf: Path, packages: Mapping[str, Path]) -> Path:
    """The folder of ROS package ``package``: given in ``packages``, else the nearest ancestor of that name."""
    if package in packages:
        return packages[package]
    for folder in urdf.parents:
        if folder.name == package:
            return folder
    raise SpecError(f"{urdf.name}: mesh package '{package}' not found in the folders above the URDF; "
                    f"name its folder in the spec file: packages: {{{package}: path/to/{package}}}")


def resolve_mesh(filename: str, urdf: Path, packages: Mapping[str, Path], meshdir: Path) -> Path:
    """The absolute path of a URDF mesh ``filename`` (see the module docstring); SpecError if it is missing."""
    if filename.startswith("package://"):
        package, _, rest = filename[len("package://"):].partition("/")
        path = _package_dir(package, urdf, packages) / rest
    elif filename.startswith("file://"):
        path = Path(filename[len("file://"):])
    else:
        path = Path(filename)
        path = path if path.is_absolute() else meshdir / path
    path = path.resolve()
    if not path.is_file():
        raise SpecError(f"{urdf.name}: mesh '{filename}': no such file {path}")
    return path


def unique_mesh_names(paths: list[Path]) -> dict[Path, str]:
    """A mesh name per distinct file: its stem, or, where files share a stem, the path below their
    common folder with ``_`` for ``/`` (and the suffix kept if only the suffix differs)."""
    by_stem: dict[str, list[Path]] = {}
    for path in dict.fromkeys(paths):
        by_stem.setdefault(path.stem, []).append(path)
    names: dict[Path, str] = {}
    for stem, group in by_stem.items():
        if len(group) == 1:
            names[group[0]] = stem
            continue
        common = Path(os.path.commonpath([p.parent for p in group]))
        below = {p: p.relative_to(common) for p in group}
        qualified = {p: "_".join((*rel.parent.parts, stem)) for p, rel in below.items()}
        if len(set(qualified.values())) < len(group):
            qualified = {p: "_".join(rel.parts).replace(".", "_") for p, rel in below.items()}
        names.update(qualified)
    taken = set(by_stem)
    for path, name in names.items():
        if name != path.stem and name in taken:
            raise SpecError(f"mesh {path}: its qualified name '{name}' is another mesh file's name")
    return names


def load_urdf(path: Path, packages: Mapping[str, Path] | None = None, meshdir: Path | None = None) -> mujoco.MjSpec:
    """An MjSpec of a URDF with its visual meshes and every link kept, meshes resolved and uniquely named.

    Args:
        path: the URDF.
        packages: ROS package name → folder, for ``package://`` paths not below a folder of that name.
        meshdir: the folder relative mesh paths start from (default: the URDF's).
    """
    path = Path(path).resolve()
    packages = {name: Path(folder).resolve() for name, folder in (packages or {}).items()}
    meshdir = Path(meshdir).resolve() if meshdir is not None else path.parent
    text = re.sub(r"<mujoco>.*?</mujoco>", "", path.read_text(), flags=re.DOTALL)  # the URDF's own block, if any
    files = {m.group(3): resolve_mesh(m.group(3), path, packages, meshdir) for m in _MESH_FILE.finditer(text)}
    names = unique_mesh_names(list(files.values()))
    # MuJoCo names a mesh by its file's stem: each file is written with its unique name as
    # the stem, and the real path is put back once MuJoCo has read the URDF.
    placeholders = {f: files[f].with_name(names[files[f]] + files[f].suffix) for f in files}
    real = {str(placeholders[f]): str(files[f]) for f in files}
    text = _MESH_FILE.sub(lambda m: m.group(1) + quoteattr(str(placeholders[m.group(3)])), text)
    text, n = re.subn(r"(<robot\b[^>]*>)", lambda m: m.group(1) + _COMPILER, text, count=1)
    if n != 1:
        raise SpecError(f"{path}: not a URDF (no <robot> element)")
    spec = mujoco.MjSpec.from_string(text)
    for mesh in spec.meshes:
        mesh.file = real.get(mesh.file, mesh.file)
    return spec
