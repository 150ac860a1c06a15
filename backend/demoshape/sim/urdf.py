"""The primitive Pepper URDF shipped with the package, and its joint chain read with the stdlib.

The URDF (``pepper.urdf`` next to this module) is the single source of the kinematic numbers:
:mod:`demoshape.sim.kinematics` reads the chain from it, pybullet and viser load the file.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

URDF_NAME = "pepper.urdf"


def urdf_path() -> Path:
    """Path of the packaged primitive Pepper URDF (package data of ``demoshape.sim``)."""
    return Path(str(resources.files("demoshape.sim").joinpath(URDF_NAME)))


@dataclass(frozen=True)
class JointSpec:
    """One URDF joint: its origin in the parent link, its axis and, if it moves, its limits."""

    name: str
    kind: str
    parent: str
    child: str
    xyz: NDArray[np.float64]
    rpy: NDArray[np.float64]
    axis: NDArray[np.float64]
    lower: float
    upper: float


def _floats(text: str | None, default: str) -> NDArray[np.float64]:
    return np.array([float(v) for v in (text or default).split()], dtype=np.float64)


@cache
def joint_specs() -> dict[str, JointSpec]:
    """All joints of the packaged URDF by name."""
    root = ET.parse(urdf_path()).getroot()
    specs: dict[str, JointSpec] = {}
    for joint in root.iter("joint"):
        origin = joint.find("origin")
        axis = joint.find("axis")
        limit = joint.find("limit")
        parent = joint.find("parent")
        child = joint.find("child")
        if parent is None or child is None:
            raise ValueError(f"joint {joint.get('name')} lacks a parent or a child")
        specs[joint.attrib["name"]] = JointSpec(
            name=joint.attrib["name"],
            kind=joint.attrib["type"],
            parent=parent.attrib["link"],
            child=child.attrib["link"],
            xyz=_floats(None if origin is None else origin.get("xyz"), "0 0 0"),
            rpy=_floats(None if origin is None else origin.get("rpy"), "0 0 0"),
            axis=_floats(None if axis is None else axis.get("xyz"), "1 0 0"),
            lower=float(limit.attrib["lower"]) if limit is not None else 0.0,
            upper=float(limit.attrib["upper"]) if limit is not None else 0.0,
        )
    return specs


def chain_to(link: str) -> tuple[JointSpec, ...]:
    """The joints from the root link down to ``link``, root first."""
    by_child = {spec.child: spec for spec in joint_specs().values()}
    chain: list[JointSpec] = []
    while link in by_child:
        spec = by_child[link]
        chain.append(spec)
        link = spec.parent
    return tuple(reversed(chain))
