"""Tests of quadclimb.highlevel.replay: loading and checking a plan, open-loop replay, media.

The plan replayed here is real: four single-foot moves (crawl order LF, RR, RF, LR, each foot
2 cm forward) on flat ground with `PARAMS`, run the way the planner runs them (each
footstep restarts from the previous one's `CompactState`), written in the documented plan
format by a small helper below.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from quadclimb import media, success
from quadclimb.artifacts import ArtifactError, atomic_save_npz, load_npz, provenance, sha256_file, write_artifact
from quadclimb.config import dump_terrain, load_terrain, resolve_obstacle
from quadclimb.highlevel import plan_io
from quadclimb.highlevel import replay as rp
from quadclimb.kinematics import get_kinematics
from quadclimb.lowlevel.move import move_foot
from quadclimb.lowlevel.params import load_params
from quadclimb.robot import CRAWL_ORDER, LEG_NAMES, load_robot
from quadclimb.scenarios import NoiseModel
from quadclimb.sim import World

STRIDE = 0.02  # m forward per footstep
# A trained controller pinned to a committed file (as tests/test_execute.py's). The hand-set
# `DEFAULT_INITIAL` came within 0.1 mm of the 1 cm slip limit on these moves: where numpy's
# AVX-512 code changes the last bits (an AMD Zen 5: README, "The CPU is part of a result") its
# fourth move ended in a support slip, and the tests here are of the replay, not of that margin.
# This one keeps its support feet within 6.7 mm on either machine.
PARAMS = load_params(Path(__file__).resolve().parents[1] / "results" / "lowlevel_eval" / "lowlevel_before_issue11.yaml")

# Continuous replay vs the planner's own measurements. The planner drops contact manifolds at
# every footstep start (set_compact_state); a continuous replay keeps them, so footstep 0 is
# bit-identical and later ones drift. Measured on this plan: base 0.6-0.7 mm, feet 0.4-0.8 mm,
# joints 4.0-6.3 mrad (numpy's AVX2 and AVX-512 code; 1.13 mm, 1.44 mm and 5.2 mrad with the
# hand-set controller); other 4-move gaits on flat ground gave up to 3.8 mm (base) and 4.3 mm (feet) — the
# scale of the ~2 mm stance-foot creep per move DESIGN.md reports. 5 mm / 0.03 rad leaves room
# for that spread while still failing on a wrong row order, a missing row or other settings.
BASE_TOL_M = 0.005
FEET_TOL_M = 0.005
Q_TOL_RAD = 0.03


def run_moves(cfg, moves):
    """Run single-foot moves as the planner does; return (world settings, root, outcomes, end)."""
    with World(cfg) as world:
        kin = get_kinematics(world.robot)
        root = world.compact_state()
        state, outcomes = root, []
        for foot, dx in moves:
            world.set_compact_state(state)
            goal = kin.foot_positions(world.omega())[foot] + np.array([dx, 0.0, 0.0])
            goal[2] = world.robot.foot_radius
            outcomes.append(move_foot(world, foot, goal, PARAMS, np.random.default_rng(0)))
            state = world.compact_state()
        omega = world.omega()
        feet = kin.foot_positions(omega)
        cg = kin.center_of_gravity(omega)
        return world.settings, root, moves, outcomes, (omega, feet, cg)


def write_plan(out: Path, cfg, settings, root, moves, outcomes, end) -> Path:
    """The plan directory in docs/plan_format.md's format (what plan_io writes)."""
    s = settings
    arrays = {
        "joint_names": np.array(load_robot().joint_names),
        "q0": root.q, "qdot0": root.qdot, "base_pos0": root.base_pos, "base_quat0": root.base_quat,
        "base_lin_vel0": root.base_lin_vel, "base_ang_vel0": root.base_ang_vel, "targets0": root.targets,
        "q_target": np.concatenate([o.targets for o in outcomes]),
        "base_pos": np.concatenate([o.base_positions for o in outcomes]),
        "q": np.concatenate([o.joint_positions for o in outcomes]),
        "footstep_index": np.concatenate([np.full(o.control_steps, k, dtype=np.int64) for k, o in enumerate(outcomes)]),
        "sim_timestep": np.float64(s.timestep), "steps_per_control": np.int64(s.steps_per_control),
        "servo_force": np.float64(s.servo_force), "servo_max_velocity": np.float64(s.servo_max_velocity),
        "position_gain": np.float64(s.position_gain), "velocity_gain": np.float64(s.velocity_gain),
        "foot_friction": np.float64(s.foot_friction), "terrain_friction": np.float64(cfg.friction),
        "link_friction": np.float64(s.link_friction),
    }  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    npz = atomic_save_npz(out / "trajectory.npz", **arrays)
    footsteps, row = [], 0
    for (foot, dx), o in zip(moves, outcomes):
        footsteps.append({
            "foot": LEG_NAMES[foot], "action_index": 0, "offset": [dx, 0.0], "target": [0.0, 0.0, 0.0],
            "status": o.status, "duration_s": o.duration, "reward": o.reward.total,
            "reward_parts": {"progress": 0.0, "time": -o.duration, "failure": 0.0},
            "final_foot_error_m": o.final_foot_error, "max_support_drift_m": o.max_support_drift,
            "min_support_margin_m": float(o.support_margin_trace.min()),
            "control_rows": [row, row + o.control_steps],
        })  # fmt: skip
        row += o.control_steps
    omega, feet, cg = end
    payload = {
        "obstacle": {"name": cfg.name, "path": str(cfg.path), "sha256": cfg.sha256},
        "success": False,
        "footsteps": footsteps,
        "totals": {"footsteps": len(footsteps), "sim_time_s": sum(o.duration for o in outcomes),
                   "discounted_return": 0.0, "planning_wall_s": 0.0, "moves_simulated": len(footsteps),
                   "beam_width": 1},
        "final_state": {"base_pos": omega[:3], "rpy": omega[3:6], "feet": feet, "cg": cg},
        "trajectory": npz.name,
        "trajectory_sha256": sha256_file(npz),
        "settings": {"gamma": 0.9},
        "params": PARAMS.to_record(),
    }
    prov = provenance(command="test_replay", seed=0, configs={"obstacle": cfg.path})
    return write_artifact(out / "plan.json", "footstep_plan", payload, prov)


@pytest.fixture(scope="module")
def flat():
    return load_terrain(resolve_obstacle("flat"))


@pytest.fixture(scope="module")
def planned(flat):
    moves = [(foot, STRIDE) for foot in CRAWL_ORDER]
    return run_moves(flat, moves)


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory, flat, planned):
    out = tmp_path_factory.mktemp("plan")
    write_plan(out, flat, *planned)
    return out


@pytest.fixture(scope="module")
def plan(plan_dir):
    return plan_io.load_plan(plan_dir / "plan.json")


@pytest.fixture(scope="module")
def clean(plan, flat):
    return rp.replay(plan, flat)


def test_the_plan_is_a_real_climb_of_reached_moves(planned, plan):
    outcomes = planned[3]
    assert [o.status for o in outcomes] == ["reached"] * 4
    assert plan.n_rows == sum(o.control_steps for o in outcomes) > 100
    assert plan.footstep_rows[0] == (0, outcomes[0].control_steps)


def test_replay_reproduces_the_planners_final_state(plan, clean):
    a = plan.arrays
    assert clean.rows == plan.n_rows
    first = plan.footstep_rows[0][1]
    # Footstep 0 starts from the same compact state in both: bit-identical.
    assert np.array_equal(clean.base_pos[:first], a["base_pos"][:first])
    assert np.array_equal(clean.q[:first], a["q"][:first])
    # Later footsteps keep contact history in the replay, not in the planner: close, not equal.
    assert 0.0 < clean.max_base_deviation_m < BASE_TOL_M
    assert clean.final_base_deviation_m < BASE_TOL_M
    assert clean.final_feet_deviation_m < FEET_TOL_M
    assert clean.max_q_deviation_rad < Q_TOL_RAD
    assert np.allclose(clean.final_cg, plan.final_state["cg"], atol=BASE_TOL_M)
    assert np.all(clean.final_feet_contact)
    assert not clean.non_foot_touches
    print(f"replay deviation: base {clean.max_base_deviation_m * 1e3:.2f} mm, feet "
          f"{clean.final_feet_deviation_m * 1e3:.2f} mm, joints {clean.max_q_deviation_rad * 1e3:.2f} mrad")


def test_replay_restarting_contacts_like_the_planner_is_exact(plan, flat):
    exact = rp.replay(plan, flat, restart_contacts_at_footsteps=True)
    assert np.array_equal(exact.base_pos, plan.arrays["base_pos"])
    assert np.array_equal(exact.q, plan.arrays["q"])
    assert exact.max_base_deviation_m == 0.0 and exact.final_feet_deviation_m == 0.0


def test_replay_is_deterministic(plan, flat, clean):
    again = rp.replay(plan, flat)
    assert np.array_equal(again.base_pos, clean.base_pos)
    assert np.array_equal(again.q, clean.q)
    assert np.array_equal(again.final_feet, clean.final_feet)
    assert again.reasons == clean.reasons


def test_flat_plan_fails_the_goal_test_for_the_right_reasons(clean, flat):
    # Four 2 cm footsteps do not carry the robot past x = 0.12 m.
    assert not clean.success
    assert any(r.startswith("feet not beyond goal") for r in clean.reasons)
    assert any(r.startswith("CG x =") for r in clean.reasons)
    assert not any("touching" in r or "roll" in r or "pitch" in r or "non-foot" in r for r in clean.reasons)
    assert "FAILED" in rp.format_report(clean)


def test_noise_changes_the_replay_and_is_deterministic_per_seed(plan, flat, clean):
    noisy = rp.replay(plan, flat, noise_seed=7)
    again = rp.replay(plan, flat, noise_seed=7)
    other = rp.replay(plan, flat, noise_seed=8)
    assert np.array_equal(noisy.base_pos, again.base_pos) and np.array_equal(noisy.q, again.q)
    assert not np.array_equal(noisy.base_pos, clean.base_pos)
    assert not np.array_equal(noisy.base_pos, other.base_pos)
    lo, hi = NoiseModel().friction_range
    assert lo <= noisy.friction_scale <= hi and noisy.friction_scale != other.friction_scale
    dev = noisy.commands - np.clip(plan.arrays["q_target"], load_robot().lower, load_robot().upper)
    assert 0.5 * noisy.servo_noise_std < dev.std() < 1.5 * noisy.servo_noise_std
    assert np.array_equal(clean.commands, plan.arrays["q_target"])  # nominal: no noise at all


def test_frames_and_gif(plan, flat, tmp_path):
    result = rp.replay(plan, flat, frame_every=50, width=64, height=48)
    n = plan.n_rows
    expected_rows = [0, *range(50, n, 50), n]  # the first state, every 50 rows, the last
    assert result.frame_rows == expected_rows
    assert len(result.frames) == len(expected_rows)  # else the all() below could pass on []
    assert all(f.shape == (48, 64, 3) and f.dtype == np.uint8 for f in result.frames)
    assert result.frames[0].std() > 0  # a picture, not a blank
    assert np.array_equal(result.base_pos, rp.replay(plan, flat).base_pos)  # rendering changes nothing
    from PIL import Image

    (gif,) = rp.save_replay_media(result, gif=tmp_path / "climb.gif")
    with Image.open(gif) as im:
        assert im.n_frames == len(result.frames)
    with pytest.raises(ValueError, match="no frames"):
        rp.save_replay_media(rp.replay(plan, flat), gif=tmp_path / "none.gif")


def test_mp4_needs_imageio_or_writes_a_file(plan, flat, tmp_path):
    result = rp.replay(plan, flat, frame_every=100, width=64, height=48)
    try:
        import imageio.v3  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        with pytest.raises(media.MediaDependencyError, match="imageio-ffmpeg"):
            rp.save_replay_media(result, mp4=tmp_path / "climb.mp4")
        assert not (tmp_path / "climb.mp4").exists()
    else:
        (mp4,) = rp.save_replay_media(result, mp4=tmp_path / "climb.mp4")
        assert mp4.stat().st_size > 1000
        assert mp4.read_bytes()[4:8] == b"ftyp"  # an MP4 container


# --------------------------------------------------------------------------------------------
# The terrain check


def test_wrong_terrain_is_refused(plan, flat, tmp_path):
    other = dump_terrain({**flat.to_dict(), "friction": 0.7}, tmp_path / "flat.yaml")
    with pytest.raises(ArtifactError) as err:
        plan_io.check_terrain(plan, other.path)
    assert err.value.key == "sha256" and "'flat'" in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(ArtifactError, match="refuses"):
        rp.replay(plan, other)


def test_terrain_defaults_to_the_recorded_one_and_accepts_an_identical_copy(plan, flat, tmp_path):
    assert plan_io.check_terrain(plan).sha256 == flat.sha256
    copy = tmp_path / "copy.yaml"
    shutil.copyfile(flat.path, copy)
    assert plan_io.check_terrain(plan, copy).path == copy.resolve()
    assert plan_io.check_terrain(plan, "flat").sha256 == flat.sha256  # a shipped name


def test_missing_recorded_terrain_falls_back_to_the_shipped_name(plan_dir, tmp_path):
    plan_json = copy_plan(plan_dir, tmp_path)
    edit_plan(plan_json, lambda d: d["obstacle"].update(path="/nonexistent/flat.yaml"))
    assert plan_io.check_terrain(plan_io.load_plan(plan_json)).name == "flat"


# --------------------------------------------------------------------------------------------
# Rejected artifacts: each a one-line ArtifactError naming the key


def copy_plan(plan_dir: Path, tmp_path: Path) -> Path:
    out = tmp_path / "plan"
    shutil.copytree(plan_dir, out)
    return out / "plan.json"


def edit_plan(plan_json: Path, change) -> None:
    doc = json.loads(plan_json.read_text())
    change(doc)
    plan_json.write_text(json.dumps(doc))


def rewrite_npz(plan_json: Path, change, rehash: bool = True) -> None:
    npz = plan_json.parent / "trajectory.npz"
    arrays = load_npz(npz)
    change(arrays)
    atomic_save_npz(npz, **arrays)
    if rehash:
        edit_plan(plan_json, lambda d: d.update(trajectory_sha256=sha256_file(npz)))


def corrupt_bytes(plan_json: Path, rehash: bool) -> None:
    npz = plan_json.parent / "trajectory.npz"
    data = bytearray(npz.read_bytes())
    data[len(data) // 2 : len(data) // 2 + 64] = b"\x00" * 64
    npz.write_bytes(bytes(data))
    if rehash:
        edit_plan(plan_json, lambda d: d.update(trajectory_sha256=sha256_file(npz)))


def truncate(plan_json: Path) -> None:
    npz = plan_json.parent / "trajectory.npz"
    npz.write_bytes(npz.read_bytes()[:100])
    edit_plan(plan_json, lambda d: d.update(trajectory_sha256=sha256_file(npz)))


CASES = {
    "corrupt npz": (lambda p: corrupt_bytes(p, rehash=True), "<file>", "readable .npz"),
    "truncated npz": (lambda p: truncate(p), "<file>", "readable .npz"),
    "changed npz, old hash": (lambda p: corrupt_bytes(p, rehash=False), "sha256", "changed or replaced"),
    "wrong trajectory hash": (lambda p: edit_plan(p, lambda d: d.update(trajectory_sha256="0" * 64)), "sha256", "recorded"),
    "missing array": (lambda p: rewrite_npz(p, lambda a: a.pop("q_target")), "q_target", "present"),
    "missing terrain friction": (lambda p: rewrite_npz(p, lambda a: a.pop("terrain_friction")), "terrain_friction", "present"),
    "short q": (lambda p: rewrite_npz(p, lambda a: a.update(q=a["q"][:-1])), "q", "shape"),
    "11 joints": (lambda p: rewrite_npz(p, lambda a: a.update(q0=a["q0"][:11])), "q0", "shape"),
    "joint order": (lambda p: rewrite_npz(p, lambda a: a.update(joint_names=a["joint_names"][::-1].copy())), "joint_names", "URDF"),
    "NaN target": (lambda p: rewrite_npz(p, lambda a: a["q_target"].__setitem__((3, 2), np.nan)), "q_target", "finite"),
    "zero timestep": (lambda p: rewrite_npz(p, lambda a: a.update(sim_timestep=np.float64(0.0))), "<sim settings>", "timestep"),
    "footstep rows": (lambda p: rewrite_npz(p, lambda a: a["footstep_index"].__setitem__(0, 1)), "footsteps[0].control_rows", "footstep_index"),
    "wrong schema_version": (lambda p: edit_plan(p, lambda d: d.update(schema_version=2)), "schema_version", "1"),
    "wrong kind": (lambda p: edit_plan(p, lambda d: d.update(kind="value_weights")), "kind", "footstep_plan"),
    "missing payload key": (lambda p: edit_plan(p, lambda d: d.pop("final_state")), "final_state", "present"),
    "missing obstacle hash": (lambda p: edit_plan(p, lambda d: d["obstacle"].pop("sha256")), "obstacle.sha256", "string"),
    "trajectory elsewhere": (lambda p: edit_plan(p, lambda d: d.update(trajectory="../trajectory.npz")), "trajectory", "file name"),
    "trajectory missing": (lambda p: (p.parent / "trajectory.npz").unlink(), "<file>", "no such file"),
    "bad JSON": (lambda p: p.write_text('{"schema_version": 1,\n "kind": '), "line 2, column 10", "valid JSON"),
    "duplicate key": (lambda p: p.write_text(p.read_text().replace('"success":', '"success": false, "success":', 1)), "success", "once"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(CASES))
def test_bad_plan_is_rejected_with_one_line(case, plan_dir, tmp_path):
    plan_json = copy_plan(plan_dir, tmp_path)
    plan_io.load_plan(plan_json)  # the untouched copy loads
    change, key, words = CASES[case]
    change(plan_json)
    with pytest.raises(ArtifactError) as err:
        plan_io.load_plan(plan_json)
    assert err.value.key == key, str(err.value)
    assert words in str(err.value) and "\n" not in str(err.value)


def test_loaded_arrays_are_read_only(plan):
    with pytest.raises(ValueError):
        plan.arrays["q_target"][0, 0] = 0.0
    assert plan.sim_settings.steps_per_control == 4 and math.isclose(plan.sim_settings.timestep, 1 / 240)
    assert "4 footsteps" in plan_io.check_plan_file(plan.plan_json)


# --------------------------------------------------------------------------------------------
# The goal test without physics


def _standing_past(goal_x: float = 0.3):
    feet = np.array([[0.40, 0.13, 0.0], [0.40, -0.13, 0.0], [0.32, 0.13, 0.0], [0.32, -0.13, 0.0]])
    return feet, np.array([0.36, 0.0, 0.07]), np.zeros(3), np.ones(4, dtype=bool), {}, goal_x


def test_climb_failures_empty_on_success():
    assert success.climb_failures(*_standing_past()) == []


@pytest.mark.parametrize(
    "change, expected",
    [
        (lambda a: a[0].__setitem__((2, 0), 0.29), "feet not beyond goal x = 0.300 m: lr x = 0.290 m"),
        (lambda a: a[1].__setitem__(0, 0.30), "CG x = 0.300 m not beyond"),
        (lambda a: a[3].__setitem__(1, False), "feet not touching the terrain at the end: rf"),
        (lambda a: a[2].__setitem__(0, math.radians(15.5)), "|roll| = 15.5 deg, not below 15 deg"),
        (lambda a: a[2].__setitem__(1, -math.radians(20.0)), "|pitch| = 20.0 deg"),
        (lambda a: a[4].update(body=1.25), "non-foot link body touched the terrain at t = 1.25 s"),
    ],
)
def test_climb_failures_names_each_failed_condition(change, expected):
    args = list(_standing_past())
    change(args)
    reasons = success.climb_failures(*args)
    assert len(reasons) == 1 and reasons[0].startswith(expected), reasons
