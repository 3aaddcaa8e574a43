"""Write `urdf/quadclimb.urdf`, the robot of the paper's section II, from a few named dimensions.

The URDF is committed; this script is how it was made and how to change it. Run
`python scripts/make_urdf.py` and commit the result. Dimensions (m, kg) follow the paper: about
10 cm tall standing, 28 cm foot span, 12 cm body length, 0.50 kg, three hobby servos per leg
(3.0 kg-cm = 0.294 N m, about 5 rad/s).

Leg geometry: each leg hangs off a hip at a body corner. The hip-yaw joint's child frame is turned
about z so that its x axis points straight out sideways (+y for left legs, -y for right legs), so
all four legs share one local chain:
  hip yaw   about local z       (positive turns the leg counter-clockwise seen from above)
  coxa      L0 along local x
  hip pitch about local -y      (positive lifts the femur)
  femur     L1 along local x
  knee      about local +y      (positive bends the tibia down relative to the femur)
  tibia     L2 along local x, a sphere foot of radius FOOT_RADIUS centred at its tip.
At q = 0 the whole leg lies straight and horizontal, pointing outward.
"""

from __future__ import annotations

import math
from pathlib import Path

BODY_SIZE = (0.12, 0.10, 0.025)  # length x, width y, thickness z
BODY_MASS = 0.300  # frame, battery, electronics and the four hip-yaw servos
HIP_X = 0.055  # hip-yaw axes at (+-HIP_X, +-HIP_Y, 0) in the body frame
HIP_Y = 0.050
L0, L1, L2 = 0.020, 0.055, 0.080  # coxa, femur, tibia lengths
FOOT_RADIUS = 0.008
COXA_MASS, FEMUR_MASS, TIBIA_MASS, FOOT_MASS = 0.025, 0.018, 0.005, 0.002
SERVO_TORQUE = 0.294  # N m (3.0 kg-cm)
SERVO_SPEED = 5.0  # rad/s
LIMITS = {  # rad
    "hip_yaw": (-1.0, 1.0),
    "hip_pitch": (-1.2, 1.5),
    "knee": (-0.3, 2.6),
}
LEGS = (  # name, hip x sign, hip y sign
    ("lf", 1.0, 1.0),
    ("rf", 1.0, -1.0),
    ("lr", -1.0, 1.0),
    ("rr", -1.0, -1.0),
)


def box_inertia(mass: float, sx: float, sy: float, sz: float) -> tuple[float, float, float]:
    return (
        mass * (sy * sy + sz * sz) / 12.0,
        mass * (sx * sx + sz * sz) / 12.0,
        mass * (sx * sx + sy * sy) / 12.0,
    )


def inertial(mass: float, xyz: tuple[float, float, float], diag: tuple[float, float, float]) -> str:
    ixx, iyy, izz = diag
    return (
        f'    <inertial>\n      <origin xyz="{xyz[0]:.6g} {xyz[1]:.6g} {xyz[2]:.6g}" rpy="0 0 0"/>\n'
        f'      <mass value="{mass:.6g}"/>\n'
        f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>\n'
        "    </inertial>\n"
    )


def box_shape(tag: str, xyz: tuple[float, float, float], size: tuple[float, float, float], color: str = "") -> str:
    material = f'      <material name="{color}"/>\n' if color and tag == "visual" else ""
    return (
        f"    <{tag}>\n      <origin xyz=\"{xyz[0]:.6g} {xyz[1]:.6g} {xyz[2]:.6g}\" rpy=\"0 0 0\"/>\n"
        f'      <geometry><box size="{size[0]:.6g} {size[1]:.6g} {size[2]:.6g}"/></geometry>\n'
        f"{material}    </{tag}>\n"
    )


def link_with_box(name: str, mass: float, length: float, thick: float, color: str) -> str:
    size = (length, thick, thick)
    centre = (length / 2.0, 0.0, 0.0)
    return (
        f'  <link name="{name}">\n'
        + inertial(mass, centre, box_inertia(mass, *size))
        + box_shape("visual", centre, size, color)
        + box_shape("collision", centre, size)
        + "  </link>\n"
    )


def revolute(name: str, parent: str, child: str, xyz, rpy, axis, limits: tuple[float, float]) -> str:
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
        f'    <origin xyz="{xyz[0]:.6g} {xyz[1]:.6g} {xyz[2]:.6g}" rpy="{rpy[0]:.9g} {rpy[1]:.9g} {rpy[2]:.9g}"/>\n'
        f'    <axis xyz="{axis[0]:g} {axis[1]:g} {axis[2]:g}"/>\n'
        f'    <limit lower="{limits[0]:g}" upper="{limits[1]:g}" effort="{SERVO_TORQUE:g}" velocity="{SERVO_SPEED:g}"/>\n'
        '    <dynamics damping="0.0" friction="0.0"/>\n'
        "  </joint>\n"
    )


def leg(name: str, sx: float, sy: float) -> str:
    mount_yaw = math.pi / 2 if sy > 0 else -math.pi / 2
    out = ""
    out += revolute(f"{name}_hip_yaw", "body", f"{name}_coxa", (sx * HIP_X, sy * HIP_Y, 0.0), (0, 0, mount_yaw), (0, 0, 1), LIMITS["hip_yaw"])
    out += link_with_box(f"{name}_coxa", COXA_MASS, L0, 0.02, "servo")
    out += revolute(f"{name}_hip_pitch", f"{name}_coxa", f"{name}_femur", (L0, 0, 0), (0, 0, 0), (0, -1, 0), LIMITS["hip_pitch"])
    out += link_with_box(f"{name}_femur", FEMUR_MASS, L1, 0.012, "servo")
    out += revolute(f"{name}_knee", f"{name}_femur", f"{name}_tibia", (L1, 0, 0), (0, 0, 0), (0, 1, 0), LIMITS["knee"])
    # The tibia's collision box stops short of the foot sphere so that only the foot touches
    # the ground in normal stance.
    tibia_len = L2 - FOOT_RADIUS
    out += (
        f'  <link name="{name}_tibia">\n'
        + inertial(TIBIA_MASS, (L2 / 2, 0, 0), box_inertia(TIBIA_MASS, L2, 0.008, 0.008))
        + box_shape("visual", (tibia_len / 2, 0, 0), (tibia_len, 0.008, 0.008), "limb")
        + box_shape("collision", (tibia_len / 2, 0, 0), (tibia_len, 0.008, 0.008))
        + "  </link>\n"
    )
    out += (
        f'  <joint name="{name}_foot_fixed" type="fixed">\n'
        f'    <parent link="{name}_tibia"/>\n    <child link="{name}_foot"/>\n'
        f'    <origin xyz="{L2:.6g} 0 0" rpy="0 0 0"/>\n'
        "  </joint>\n"
    )
    inertia_sphere = 0.4 * FOOT_MASS * FOOT_RADIUS**2
    out += (
        f'  <link name="{name}_foot">\n'
        + inertial(FOOT_MASS, (0, 0, 0), (inertia_sphere,) * 3)
        + f'    <visual>\n      <geometry><sphere radius="{FOOT_RADIUS:g}"/></geometry>\n      <material name="foot"/>\n    </visual>\n'
        + f'    <collision>\n      <geometry><sphere radius="{FOOT_RADIUS:g}"/></geometry>\n    </collision>\n'
        + "  </link>\n"
    )
    return out


def urdf_text() -> str:
    body = (
        '  <link name="body">\n'
        + inertial(BODY_MASS, (0, 0, 0), box_inertia(BODY_MASS, *BODY_SIZE))
        + box_shape("visual", (0, 0, 0), BODY_SIZE, "body")
        + box_shape("collision", (0, 0, 0), BODY_SIZE)
        + "  </link>\n"
    )
    materials = (
        '  <material name="body"><color rgba="0.20 0.35 0.70 1"/></material>\n'
        '  <material name="servo"><color rgba="0.15 0.15 0.15 1"/></material>\n'
        '  <material name="limb"><color rgba="0.75 0.75 0.78 1"/></material>\n'
        '  <material name="foot"><color rgba="0.85 0.25 0.15 1"/></material>\n'
    )
    header = "<?xml version=\"1.0\"?>\n<!-- Generated by scripts/make_urdf.py; edit that, not this. -->\n"
    return header + '<robot name="quadclimb">\n' + materials + body + "".join(leg(*spec) for spec in LEGS) + "</robot>\n"


def main() -> None:
    out = Path(__file__).resolve().parent.parent / "urdf" / "quadclimb.urdf"
    out.write_text(urdf_text())
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
