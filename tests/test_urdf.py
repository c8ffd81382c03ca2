"""Tests of the URDF reader (src/poise/robot/urdf.py): mesh paths resolved as the URDF gives them.

A tiny synthetic URDF in a ROS-like tree, with two ``base_link.STL`` in different folders, a
``package://`` path, a path into a subfolder and a package found only through ``packages``;
real binary STL files written with numpy, compiled by MuJoCo.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from poise.errors import SpecError
from poise.robot.urdf import load_urdf, unique_mesh_names

#: The twelve triangles of a box (two per face), as indices into its eight corners.
_BOX_FACES = np.array([[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6], [0, 4, 5], [0, 5, 1],
                       [1, 5, 6], [1, 6, 2], [2, 6, 7], [2, 7, 3], [3, 7, 4], [3, 4, 0]])


def write_box_stl(path: Path, size_m: tuple[float, float, float]) -> None:
    """A binary STL of an axis-aligned box of ``size_m`` centred on the origin."""
    half = np.asarray(size_m) / 2
    corners = np.array([[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
                        [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]) * half
    record = np.dtype([("normal", "<f4", 3), ("vertices", "<f4", (3, 3)), ("attribute", "<u2")])
    triangles = np.zeros(len(_BOX_FACES), dtype=record)
    triangles["vertices"] = corners[_BOX_FACES]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(b"\0" * 80 + np.uint32(len(triangles)).tobytes() + triangles.tobytes())


def link(name: str, mesh: str) -> str:
    """A URDF link with one visual mesh."""
    return (f'<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0"'
            f' ixz="0" iyz="0"/></inertial><visual><geometry><mesh filename="{mesh}"/></geometry></visual></link>')


def fixed(parent: str, child: str) -> str:
    """A fixed URDF joint."""
    return f'<joint name="{child}_joint" type="fixed"><parent link="{parent}"/><child link="{child}"/></joint>'


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    """``my_robot/urdf/robot.urdf`` with meshes in ``my_robot/meshes/{torso,gripper,leg}`` and ``vendor/``."""
    root = tmp_path / "ws" / "my_robot"
    write_box_stl(root / "meshes" / "torso" / "base_link.STL", (0.4, 0.3, 0.2))
    write_box_stl(root / "meshes" / "gripper" / "base_link.STL", (0.04, 0.03, 0.02))
    write_box_stl(root / "meshes" / "leg" / "shin.stl", (0.1, 0.1, 0.5))
    write_box_stl(tmp_path / "elsewhere" / "vendor_parts" / "hand.stl", (0.08, 0.08, 0.08))
    urdf = root / "urdf" / "robot.urdf"
    urdf.parent.mkdir(parents=True)
    urdf.write_text(
        '<robot name="my_robot">'
        + link("base", "package://my_robot/meshes/torso/base_link.STL")
        + link("gripper", "package://my_robot/meshes/gripper/base_link.STL")
        + link("shin", "../meshes/leg/shin.stl")
        + link("hand", "package://vendor_parts/hand.stl")
        + fixed("base", "gripper") + fixed("base", "shin") + fixed("base", "hand")
        + "</robot>")
    return urdf


def mesh_extent(model: mujoco.MjModel, name: str) -> np.ndarray:
    """The extent (3,) of a compiled mesh's vertices (m)."""
    m = model.mesh(name).id
    start, count = model.mesh_vertadr[m], model.mesh_vertnum[m]
    vertices = model.mesh_vert[start:start + count]
    return np.sort(vertices.max(axis=0) - vertices.min(axis=0))


def test_package_and_subfolder_meshes_resolve_without_name_clashes(tree: Path, tmp_path: Path) -> None:
    """Both base_link.STL survive as two meshes named by their folders, each with its own geometry; the
    package above the URDF, the relative subfolder path and a package given by folder all resolve."""
    spec = load_urdf(tree, packages={"vendor_parts": tmp_path / "elsewhere" / "vendor_parts"})
    files = {mesh.name: Path(mesh.file) for mesh in spec.meshes}
    root = tree.parent.parent
    assert files == {
        "torso_base_link": root / "meshes" / "torso" / "base_link.STL",
        "gripper_base_link": root / "meshes" / "gripper" / "base_link.STL",
        "shin": root / "meshes" / "leg" / "shin.stl",
        "hand": tmp_path / "elsewhere" / "vendor_parts" / "hand.stl",
    }
    model = spec.compile()
    assert np.allclose(mesh_extent(model, "torso_base_link"), [0.2, 0.3, 0.4])
    assert np.allclose(mesh_extent(model, "gripper_base_link"), [0.02, 0.03, 0.04])
    assert np.allclose(mesh_extent(model, "shin"), [0.1, 0.1, 0.5])
    geoms = {model.body(int(model.geom_bodyid[g])).name: model.mesh(int(model.geom_dataid[g])).name
             for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH}
    assert geoms == {"base": "torso_base_link", "gripper": "gripper_base_link", "shin": "shin", "hand": "hand"}


def test_meshdir_is_where_relative_paths_start(tree: Path, tmp_path: Path) -> None:
    """With meshdir, a relative mesh path starts there instead of at the URDF's folder."""
    text = tree.read_text().replace("../meshes/leg/shin.stl", "leg/shin.stl")
    tree.write_text(text)
    spec = load_urdf(tree, packages={"vendor_parts": tmp_path / "elsewhere" / "vendor_parts"},
                     meshdir=tree.parent.parent / "meshes")
    assert Path(next(m.file for m in spec.meshes if m.name == "shin")) == tree.parent.parent / "meshes/leg/shin.stl"


def test_an_unresolvable_mesh_is_named_on_one_line(tree: Path, tmp_path: Path) -> None:
    """A package found nowhere says how to name its folder; a missing file names the path looked at."""
    with pytest.raises(SpecError, match=r"robot.urdf: mesh package 'vendor_parts' not found .* packages: "
                                        r"\{vendor_parts: path/to/vendor_parts\}"):
        load_urdf(tree)
    tree.write_text(tree.read_text().replace("shin.stl", "knee.stl"))
    with pytest.raises(SpecError, match=r"mesh '\.\./meshes/leg/knee\.stl': no such file .*knee\.stl") as error:
        load_urdf(tree, packages={"vendor_parts": tmp_path / "elsewhere" / "vendor_parts"})
    assert "\n" not in str(error.value)


def test_names_are_file_stems_unless_they_clash() -> None:
    """Distinct stems keep MuJoCo's names; clashing ones are qualified by their folders, or their suffix."""
    names = unique_mesh_names([Path("/r/a/x.stl"), Path("/r/b/c/x.stl"), Path("/r/a/y.stl"), Path("/r/a/x.stl"),
                               Path("/r/d/z.stl"), Path("/r/d/z.STL")])
    assert names == {Path("/r/a/x.stl"): "a_x", Path("/r/b/c/x.stl"): "b_c_x", Path("/r/a/y.stl"): "y",
                     Path("/r/d/z.stl"): "z_stl", Path("/r/d/z.STL"): "z_STL"}
