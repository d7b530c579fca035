"""stamp.Robot and stamp.Group: the PR2's state layout, groups and poses as `stamp robot` gives
them, forward kinematics, self-collision and errors."""

import json

import numpy as np
import pytest

import stamp
from conftest import PR2_SRDF, PR2_URDF


@pytest.fixture(scope="module")
def pr2():
    return stamp.Robot.load(PR2_URDF, srdf=PR2_SRDF)


def test_the_layout_and_groups_match_the_command(cli, pr2):
    status, stdout, stderr = cli("robot", PR2_URDF, "--srdf", PR2_SRDF, "--json")
    assert status == 0, stderr
    summary = json.loads(stdout)
    assert pr2.name == summary["name"]
    assert len(pr2.joint_names) == summary["state_dim"]
    assert pr2.joint_names[:3] == ["base_x", "base_y", "base_theta"]
    assert pr2.limits.shape == (summary["state_dim"], 2) and pr2.limits.dtype == np.float64
    assert set(pr2.groups) == {g["name"] for g in summary["groups"]}
    for expected in summary["groups"]:
        group = pr2.groups[expected["name"]]
        assert group.name == expected["name"]
        assert group.joints == [j["name"] for j in expected["joints"]]
        assert len(group.variables) == len(group.indices) == expected["dim"]
        assert group.planning == expected["planning"]
        assert group.limits.shape == (expected["dim"], 2)
        assert [pr2.joint_names[i] for i in group.indices] == group.variables
        for joint in expected["joints"]:
            if "lower" in joint:
                row = group.variables.index(joint["name"])
                assert group.limits[row].tolist() == [joint["lower"], joint["upper"]]
    assert pr2.warnings == []


def test_named_poses_apply_to_states(pr2):
    poses = pr2.named_poses
    assert "tuck" in poses["left_arm"]
    tuck = poses["left_arm"]["tuck"]
    group = pr2.groups["left_arm"]
    assert tuck.shape == (len(group.variables),)
    q = pr2.apply_named_pose(pr2.default_state(), "left_arm", "tuck")
    assert q[group.indices].tolist() == tuck.tolist()
    with pytest.raises(stamp.RobotError):
        pr2.apply_named_pose(pr2.default_state(), "left_arm", "no-such-pose")


def test_fk_gives_the_commands_poses(cli, pr2):
    q = pr2.default_state()
    names = pr2.joint_names
    q[names.index("base_x")] = 1.0
    q[names.index("torso_lift_joint")] = 0.2
    poses = pr2.fk(q)
    status, stdout, stderr = cli(
        "robot", PR2_URDF, "--srdf", PR2_SRDF, "--fk", "base_x=1,torso_lift_joint=0.2"
    )
    assert status == 0, stderr
    expected = json.loads(stdout)["links"]
    assert set(poses) == set(expected)
    for link, pose in poses.items():
        assert pose.shape == (4, 4) and pose.dtype == np.float64
        assert pose[3].tolist() == [0.0, 0.0, 0.0, 1.0]
        assert pose[:3, 3].tolist() == pytest.approx(expected[link]["xyz"], abs=1e-12)
        w, x, y, z = expected[link]["wxyz"]
        rotation = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        assert np.allclose(pose[:3, :3], rotation, atol=1e-12)


def test_self_collision(pr2):
    assert not pr2.in_collision(pr2.default_state())
    q = pr2.apply_named_pose(pr2.default_state(), "left_arm", "tuck")
    q = pr2.apply_named_pose(q, "right_arm", "tuck")
    assert not pr2.in_collision(q)
    # The right shoulder panned to its lower limit swings the arm into the body.
    names = pr2.joint_names
    i = names.index("r_shoulder_pan_joint")
    q = pr2.default_state()
    q[i] = pr2.limits[i][0]
    assert pr2.in_collision(q)


@pytest.mark.parametrize("method", ["fk", "in_collision"])
def test_bad_states_raise_robot_error(pr2, method):
    call = getattr(pr2, method)
    with pytest.raises(stamp.RobotError, match="the model needs"):
        call(np.zeros(3))
    q = pr2.default_state()
    q[5] = np.nan
    with pytest.raises(stamp.RobotError, match="NaN"):
        call(q)
    with pytest.raises((TypeError, ValueError)):
        call(np.zeros((2, len(pr2.joint_names))))
    with pytest.raises((TypeError, ValueError)):
        call(["a"] * len(pr2.joint_names))


def test_fk_refuses_values_outside_the_limits(pr2):
    names = pr2.joint_names
    q = pr2.default_state()
    i = names.index("torso_lift_joint")
    q[i] = pr2.limits[i][1] + 1.0
    with pytest.raises(stamp.RobotError, match="outside its limits"):
        pr2.fk(q)


def test_loading_errors_raise_robot_error_with_the_commands_message(cli, tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="x">\n  <link name="a">\n</robot>\n')
    with pytest.raises(stamp.RobotError) as caught:
        stamp.Robot.load(bad)
    assert isinstance(caught.value, stamp.StampError)
    status, _, stderr = cli("robot", bad)
    assert status == 2
    assert stderr.strip() == f"stamp: {caught.value}"
    with pytest.raises(stamp.RobotError, match="cannot read"):
        stamp.Robot.load(tmp_path / "absent.urdf")


def test_a_problems_robot_is_the_pr2(pr2):
    from conftest import MINIMAL

    robot = stamp.Problem.load(MINIMAL).robot
    assert robot.joint_names == pr2.joint_names
    assert robot.limits.tolist() == pr2.limits.tolist()
