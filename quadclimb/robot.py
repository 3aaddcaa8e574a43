"""The fixed robot description, read once from the URDF.

Nothing here changes after load: kinematics, the simulator and the controllers share one
`RobotModel`, and per-call state lives in plain arrays (pinocchio's model/data split).

Conventions (DESIGN.md): feet LF=0, RF=1, LR=2, RR=3; the 12 joints leg by leg, each leg
(hip yaw, hip pitch, knee). The body frame is the URDF's base link frame, whose origin is also the
base link's centre of mass, so PyBullet's base position is the body origin.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from quadclimb.resources import data_root, urdf_path

PACKAGE_ROOT = data_root()  # the folder holding configs/ and urdf/, in a checkout or a wheel
DEFAULT_URDF = urdf_path()

LEG_NAMES = ("lf", "rf", "lr", "rr")
JOINT_KINDS = ("hip_yaw", "hip_pitch", "knee")
FOOT_INDEX = {name: i for i, name in enumerate(LEG_NAMES)}
CRAWL_ORDER = (0, 3, 1, 2)  # LF, RR, RF, LR (paper footnote 5)
N_JOINTS = 12
N_STATE = 18


def body_to_world_xy(xy_body: np.ndarray, origin_xy: np.ndarray, yaw: float) -> np.ndarray:
    """(N, 2) world xy of points given in a frame at `origin_xy` (2,) turned by `yaw` rad about z.
    Evaluated as origin + c x - s y, left to right, the arithmetic the planner's placements
    always used (plans are compared bit for bit)."""
    xy = np.atleast_2d(np.asarray(xy_body, dtype=float))
    c, s = math.cos(yaw), math.sin(yaw)
    return np.column_stack([origin_xy[0] + c * xy[:, 0] - s * xy[:, 1], origin_xy[1] + s * xy[:, 0] + c * xy[:, 1]])


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), the URDF and PyBullet convention."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@dataclass(frozen=True)
class LinkMass:
    name: str
    mass: float  # kg
    com: np.ndarray  # (3,) m, centre of mass in the link frame


@dataclass(frozen=True)
class LegChain:
    """One leg as a serial chain body -> hip yaw -> hip pitch -> knee -> foot.

    `origins[k]` / `rotations[k]` place joint k's frame in its parent's frame (URDF <origin>),
    `axes[k]` is its rotation axis in its own frame; `foot_offset` is the foot centre in the tibia
    frame. `links[k]` is the link that joint k moves (coxa, femur, tibia) and `foot_link` the foot.
    """

    name: str
    origins: np.ndarray  # (3, 3)
    rotations: np.ndarray  # (3, 3, 3)
    axes: np.ndarray  # (3, 3) unit vectors
    foot_offset: np.ndarray  # (3,)
    links: tuple[LinkMass, LinkMass, LinkMass]
    foot_link: LinkMass


@dataclass(frozen=True)
class RobotModel:
    urdf_path: Path
    joint_names: tuple[str, ...]  # 12, in state order
    link_names: tuple[str, ...]  # per leg: coxa, femur, tibia, foot (16 links, URDF order)
    lower: np.ndarray  # (12,) rad
    upper: np.ndarray  # (12,) rad
    max_torque: np.ndarray  # (12,) N m
    max_velocity: np.ndarray  # (12,) rad/s
    legs: tuple[LegChain, LegChain, LegChain, LegChain]
    body: LinkMass
    foot_radius: float  # m
    body_size: np.ndarray  # (3,) m, the body box's full extents
    coxa_length: float
    femur_length: float
    tibia_length: float

    @property
    def total_mass(self) -> float:
        return self.body.mass + sum(link.mass for leg in self.legs for link in (*leg.links, leg.foot_link))


def _floats(text: str | None, n: int, default: float = 0.0) -> np.ndarray:
    if text is None:
        return np.full(n, default)
    values = np.array([float(v) for v in text.split()])
    if values.shape != (n,):
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return values


def _link_mass(link: ET.Element) -> LinkMass:
    inertial = link.find("inertial")
    if inertial is None:
        raise ValueError(f"link {link.get('name')} has no <inertial>")
    origin = inertial.find("origin")
    com = _floats(origin.get("xyz") if origin is not None else None, 3)
    return LinkMass(link.get("name"), float(inertial.find("mass").get("value")), com)


def _box_size(link: ET.Element) -> np.ndarray:
    box = link.find("collision/geometry/box")
    return _floats(box.get("size"), 3)


@lru_cache(maxsize=4)
def load_robot(urdf_path: str | Path = DEFAULT_URDF) -> RobotModel:
    """Parse the robot URDF (cached: the model is immutable)."""
    path = Path(urdf_path).resolve()
    root = ET.parse(path).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    joints = {j.get("name"): j for j in root.findall("joint")}

    def origin(joint: ET.Element) -> tuple[np.ndarray, np.ndarray]:
        o = joint.find("origin")
        xyz = _floats(o.get("xyz") if o is not None else None, 3)
        rpy = _floats(o.get("rpy") if o is not None else None, 3)
        return xyz, rpy_matrix(*rpy)

    legs, names, lower, upper, torque, speed, link_names = [], [], [], [], [], [], []
    for leg_name in LEG_NAMES:
        origins, rotations, axes, masses = [], [], [], []
        for kind in JOINT_KINDS:
            j = joints[f"{leg_name}_{kind}"]
            xyz, rot = origin(j)
            axis = _floats(j.find("axis").get("xyz"), 3)
            lim = j.find("limit")
            origins.append(xyz)
            rotations.append(rot)
            axes.append(axis / np.linalg.norm(axis))
            masses.append(_link_mass(links[j.find("child").get("link")]))
            names.append(j.get("name"))
            lower.append(float(lim.get("lower")))
            upper.append(float(lim.get("upper")))
            torque.append(float(lim.get("effort")))
            speed.append(float(lim.get("velocity")))
        foot_joint = joints[f"{leg_name}_foot_fixed"]
        foot_offset, _ = origin(foot_joint)
        foot_link = _link_mass(links[foot_joint.find("child").get("link")])
        link_names += [m.name for m in masses] + [foot_link.name]
        legs.append(
            LegChain(
                leg_name,
                np.stack(origins),
                np.stack(rotations),
                np.stack(axes),
                foot_offset,
                tuple(masses),
                foot_link,
            )
        )
    foot_sphere = links[f"{LEG_NAMES[0]}_foot"].find("collision/geometry/sphere")
    lf = legs[0]
    return RobotModel(
        urdf_path=path,
        joint_names=tuple(names),
        link_names=tuple(link_names),
        lower=np.array(lower),
        upper=np.array(upper),
        max_torque=np.array(torque),
        max_velocity=np.array(speed),
        legs=tuple(legs),
        body=_link_mass(links["body"]),
        foot_radius=float(foot_sphere.get("radius")),
        body_size=_box_size(links["body"]),
        coxa_length=float(np.linalg.norm(lf.origins[1])),
        femur_length=float(np.linalg.norm(lf.origins[2])),
        tibia_length=float(np.linalg.norm(lf.foot_offset)),
    )


@dataclass(frozen=True)
class Stance:
    """A nominal standing posture: body height above the ground under it and the four foot
    centres in the body frame (x forward, y left). The foot centre sits one foot radius above the
    ground, so `feet_body[:, 2] = -(body_height - foot_radius)`."""

    body_height: float  # m, body origin above the ground
    feet_body: np.ndarray  # (4, 3) m


NOMINAL_FOOT_X = 0.075  # m, |x| of the nominal foot centres in the body frame
NOMINAL_FOOT_Y = 0.128  # m, |y|: with an 8 mm foot the span is 27 cm (paper section II: 28 cm wide)
NOMINAL_BODY_HEIGHT = 0.075  # m: body top at ~8.8 cm, servo horns at ~10 cm (paper: ~10 cm tall)


def nominal_stance(robot: RobotModel) -> Stance:
    feet = np.array(
        [
            [NOMINAL_FOOT_X, NOMINAL_FOOT_Y],
            [NOMINAL_FOOT_X, -NOMINAL_FOOT_Y],
            [-NOMINAL_FOOT_X, NOMINAL_FOOT_Y],
            [-NOMINAL_FOOT_X, -NOMINAL_FOOT_Y],
        ]
    )
    z = np.full((4, 1), -(NOMINAL_BODY_HEIGHT - robot.foot_radius))
    return Stance(NOMINAL_BODY_HEIGHT, np.hstack([feet, z]))
