"""Pictures of a World with PyBullet's TinyRenderer (CPU, headless): cameras and RGB frames."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadclimb.sim.bullet import pybullet


@dataclass(frozen=True)
class Camera:
    """A look-at camera (PyBullet's yaw/pitch convention).

    `target` (3,) m, the point looked at; `distance` m from it; `yaw_deg` the heading of the view
    direction: -90 looks along +x (from behind the robot), 0 along +y, 180 along -y (from the
    robot's left); `pitch_deg` negative looks down; `fov_deg` the vertical field of view.
    """

    target: tuple[float, float, float]
    distance: float = 0.6
    yaw_deg: float = 45.0
    pitch_deg: float = -30.0
    fov_deg: float = 45.0


def default_camera(base_pos: tuple[float, float, float] | np.ndarray, goal_x: float, body_height: float) -> Camera:
    """A 3/4 view from behind-left of the robot (camera 55 deg off the travel direction,
    looking down 28 deg), aimed a little ahead of the body at `base_pos` so the robot and the
    near face of the obstacle are both in frame. The aim follows the body (its height too, less
    the nominal standing `body_height`, rather than the terrain's under the aim point, which
    would jump at a box edge), so the frames of a climb stay framed.

    Why not from the front: a step's face looks toward -x, so from the front it is hidden and
    the step's top hides the front feet (compared in renders of every shipped terrain).
    """
    ahead = min(0.06, max(0.0, 0.5 * (goal_x - base_pos[0])))  # m; more pushes the robot out of frame
    aim_z = base_pos[2] - body_height + 0.03  # 3 cm above the ground under a standing body
    return Camera(target=(base_pos[0] + ahead, base_pos[1], aim_z), distance=0.6, yaw_deg=-145.0, pitch_deg=-28.0)


def render_image(client: int, camera: Camera, width: int = 480, height: int = 360) -> np.ndarray:
    """(height, width, 3) uint8 RGB image of PyBullet client `client` seen by `camera`."""
    cam, c = camera, client
    view = pybullet.computeViewMatrixFromYawPitchRoll(
        cameraTargetPosition=[float(v) for v in cam.target],
        distance=float(cam.distance),
        yaw=float(cam.yaw_deg),
        pitch=float(cam.pitch_deg),
        roll=0.0,
        upAxisIndex=2,
        physicsClientId=c,
    )
    proj = pybullet.computeProjectionMatrixFOV(
        fov=float(cam.fov_deg), aspect=width / height, nearVal=0.01, farVal=10.0, physicsClientId=c
    )
    _, _, rgba, _, _ = pybullet.getCameraImage(
        int(width),
        int(height),
        viewMatrix=view,
        projectionMatrix=proj,
        renderer=pybullet.ER_TINY_RENDERER,
        lightDirection=[0.4, -0.6, 1.0],
        shadow=1,
        physicsClientId=c,
    )
    return np.asarray(rgba, dtype=np.uint8).reshape(int(height), int(width), 4)[..., :3].copy()


def add_marker(client: int, position: np.ndarray, radius: float = 0.006,
               rgba: tuple[float, float, float, float] = (0.1, 0.8, 0.2, 1.0)) -> int:
    """A small sphere drawn at `position` (3,) m for pictures (a planned foothold, say): a visual
    shape only, with no collision shape and no mass, so it touches nothing and no contact or
    motion of the simulation changes. Returns its body id (`remove_marker`). Add markers only
    to a World that is not restored afterwards: a saved state does not know the new body."""
    shape = pybullet.createVisualShape(pybullet.GEOM_SPHERE, radius=float(radius), rgbaColor=list(rgba),
                                       physicsClientId=client)
    return pybullet.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=shape,
                                    basePosition=[float(v) for v in position], physicsClientId=client)


def remove_marker(client: int, body: int) -> None:
    """Remove a marker `add_marker` made."""
    pybullet.removeBody(body, physicsClientId=client)
