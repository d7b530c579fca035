"""stamp.Problem, stamp.Run, stamp.Solution, stamp.Edge: loading, solving, results identical to
`stamp solve --json`, errors, pickling and thread-parallel solves."""

import json
import pickle
import shutil
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import stamp
from conftest import MINIMAL, MOTIVATING, OFFICE1, PR2_URDF, without_measured


@pytest.fixture(scope="module")
def office1():
    return stamp.Problem.load(OFFICE1)


def test_selectors_lists_every_selector_with_mdp_the_default():
    names = stamp.selectors()
    assert {"mdp", "dijkstra", "mdp-paper", "mdp-dominant", "mdp-lookahead"} <= set(names)
    assert stamp.Problem.load(MINIMAL).selector == "mdp"


def test_a_loaded_problem_shows_its_file_and_state(office1):
    assert office1.name
    assert isinstance(office1.description, str)
    assert office1.path == str(OFFICE1)
    q = office1.initial_state
    assert q.dtype == np.float64 and q.shape == (len(office1.joint_names),)
    assert office1.joint_names[:3] == ["base_x", "base_y", "base_theta"]
    assert office1.robot.joint_names == office1.joint_names
    assert isinstance(office1.seed, int)
    assert "office1" in repr(office1) or office1.name in repr(office1)


@pytest.mark.parametrize("selector", ["mdp", "dijkstra"])
@pytest.mark.parametrize("seed", [1, 2])
def test_solve_gives_what_the_command_prints(cli, office1, selector, seed):
    run = office1.solve(selector=selector, seed=seed, iterations=1000)
    status, stdout, stderr = cli(
        "solve", OFFICE1, "--selector", selector, "--seed", seed, "--iterations", 1000, "--json"
    )
    assert status in (0, 1), stderr
    assert without_measured(run.to_json()) == without_measured(stdout)
    # The text differs only in the measured numbers: same keys, same layout.
    assert run.to_json().count("\n") == stdout.count("\n")
    assert run.to_json().endswith("}\n")
    assert run.solved == (status == 0)


def test_a_run_carries_metrics_and_a_solution_of_numpy_arrays(office1):
    run = office1.solve(seed=1, iterations=1000)
    assert run.solved and run.selector == "mdp" and run.seed == 1
    report = json.loads(run.to_json())
    assert set(run.metrics) == set(report["metrics"])
    assert without_measured({"metrics": run.metrics})["metrics"] == without_measured(report)["metrics"]
    solution = run.solution
    assert solution.joint_names == report["solution"]["joint_names"]
    assert solution.initial_state.dtype == np.float64
    assert len(solution) == len(solution.edges) == len(report["solution"]["edges"])
    assert solution.task_path[0] == solution.edges[0].source
    assert solution.task_path[-1] == solution.edges[-1].target
    for edge, expected in zip(solution.edges, report["solution"]["edges"]):
        assert (edge.source, edge.target) == (expected["from"], expected["to"])
        assert edge.groups == expected["space"]
        assert edge.moved_joints == expected["moved_joints"]
        assert edge.states.dtype == np.float64
        assert edge.states.shape == (len(expected["states"]), len(solution.joint_names))
        assert edge.states.tolist() == expected["states"]
        assert edge.probability == expected["probability"]
        assert edge.length == expected["length"]
        with pytest.raises(ValueError):
            edge.states[0, 0] = 1.0  # results are read-only
    assert run.metrics["length"] == pytest.approx(sum(e.length for e in solution.edges))


def test_the_problem_files_defaults_are_the_commands_defaults(cli):
    run = stamp.Problem.load(MINIMAL).solve(iterations=500)
    _, stdout, _ = cli("solve", MINIMAL, "--iterations", 500, "--json")
    assert without_measured(run.to_json()) == without_measured(stdout)


def test_an_unsolved_run_has_no_solution(cli):
    problem = stamp.Problem.load(OFFICE1)
    run = problem.solve(seed=1, iterations=1, max_time=0.01, dt=0.01)
    status, stdout, _ = cli(
        "solve", OFFICE1, "--seed", 1, "--iterations", 1, "--max-time", 0.01, "--dt", 0.01, "--json"
    )
    assert not run.solved and run.solution is None
    assert status == 1
    assert without_measured(run.to_json()) == without_measured(stdout)


def test_from_toml_resolves_relative_paths_from_base_dir(cli, tmp_path):
    shutil.copytree(PR2_URDF.parent, tmp_path / "pr2")
    text = MINIMAL.read_text().replace(
        "[robot]\n", '[robot]\nurdf = "pr2/pr2.urdf"\nsrdf = "pr2/pr2.srdf"\n', 1
    )
    assert "pr2/pr2.urdf" in text
    (tmp_path / "problem.toml").write_text(text)
    problem = stamp.Problem.from_toml(text, base_dir=tmp_path)
    run = problem.solve(seed=2, iterations=1000)
    status, stdout, stderr = cli(
        "solve", tmp_path / "problem.toml", "--seed", 2, "--iterations", 1000, "--json"
    )
    assert status == 0, stderr
    assert without_measured(run.to_json()) == without_measured(stdout)
    with pytest.raises(stamp.ProblemError):
        stamp.Problem.from_toml(text, base_dir=tmp_path / "elsewhere")
    assert stamp.Problem.from_toml(MINIMAL.read_text()).path == "<memory>"


def test_a_bad_problem_file_raises_problem_error_with_its_line(tmp_path, cli):
    lines = MINIMAL.read_text().splitlines()
    lines.insert(3, 'title = "unterminated')  # a syntax error on line 4
    bad = tmp_path / "bad.toml"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(stamp.ProblemError) as caught:
        stamp.Problem.load(bad)
    error = caught.value
    assert isinstance(error, stamp.StampError) and isinstance(error, ValueError)
    assert error.path == str(bad)
    assert error.line == 4
    status, _, stderr = cli("solve", bad)
    assert status == 2
    assert stderr.strip() == f"stamp: {error}"


def test_an_invalid_value_names_its_line_in_text():
    text = MINIMAL.read_text().replace("format = 1", "format = 7", 1)
    with pytest.raises(stamp.ProblemError) as caught:
        stamp.Problem.from_toml(text)
    assert caught.value.path == "<memory>"
    assert caught.value.line == 1 + text.splitlines().index("format = 7")
    assert "unsupported format version 7" in str(caught.value)


def test_a_missing_file_raises_problem_error_without_a_line(tmp_path):
    with pytest.raises(stamp.ProblemError) as caught:
        stamp.Problem.load(tmp_path / "absent.toml")
    assert caught.value.line is None
    assert "cannot read" in str(caught.value)


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        ({"selector": "astar"}, "unknown selector 'astar'"),
        ({"dt": float("nan")}, "dt"),
        ({"dt": -1.0}, "dt"),
        ({"max_time": 0.0}, "max_time"),
        ({"max_time": float("inf")}, "max_time"),
        ({"iterations": 0}, "iterations"),
    ],
)
def test_bad_solve_arguments_raise_stamp_error(kwargs, needle):
    problem = stamp.Problem.load(MINIMAL)
    with pytest.raises(stamp.StampError, match=needle):
        problem.solve(**kwargs)


@pytest.mark.parametrize("kwargs", [{"seed": -1}, {"seed": "one"}, {"iterations": -5}])
def test_badly_typed_arguments_raise_not_crash(kwargs):
    with pytest.raises((TypeError, OverflowError)):
        stamp.Problem.load(MINIMAL).solve(**kwargs)


def test_robot_valid_checks_limits_the_world_and_self_collision(office1):
    q0 = office1.initial_state
    assert office1.robot_valid(q0)
    names = office1.joint_names
    limits = office1.robot.limits
    q = q0.copy()
    i = names.index("r_shoulder_pan_joint")
    q[i] = limits[i][0]  # the arm swung into the body
    assert office1.robot.in_collision(q) and not office1.robot_valid(q)
    q = q0.copy()
    i = names.index("torso_lift_joint")
    q[i] = limits[i][1] + 0.1  # beyond the joint's limit
    assert not office1.robot_valid(q)
    minimal = stamp.Problem.load(MINIMAL)
    q = minimal.initial_state.copy()
    q[:2] = [2.5, 3.4]  # the base inside the crate
    assert minimal.robot_valid(minimal.initial_state)
    assert not minimal.robot.in_collision(q) and not minimal.robot_valid(q)
    with pytest.raises(stamp.RobotError, match="the model needs"):
        office1.robot_valid(q0[:-1])
    q = q0.copy()
    q[4] = float("nan")
    with pytest.raises(stamp.RobotError, match="NaN"):
        office1.robot_valid(q)
    with pytest.raises((TypeError, ValueError)):
        office1.robot_valid(np.zeros((2, 2)))


def test_runs_pickle_exactly(office1):
    run = office1.solve(seed=3, iterations=1000)
    back = pickle.loads(pickle.dumps(run))
    assert isinstance(back, stamp.Run)
    assert back.to_json() == run.to_json()  # measured metrics included: every bit kept
    assert back.metrics == run.metrics
    assert np.array_equal(back.solution.edges[0].states, run.solution.edges[0].states)


def test_problems_pickle_as_their_path_or_text(office1):
    back = pickle.loads(pickle.dumps(office1))
    assert back.path == office1.path
    assert without_measured(back.solve(seed=1, iterations=300).to_json()) == without_measured(
        office1.solve(seed=1, iterations=300).to_json()
    )
    text = stamp.Problem.from_toml(MOTIVATING.read_text(), base_dir=MOTIVATING.parent)
    back = pickle.loads(pickle.dumps(text))
    assert back.path == text.path


def test_thread_parallel_solves_equal_serial_ones(office1):
    seeds = range(1, 9)

    def solve(seed):
        return without_measured(office1.solve(seed=seed, iterations=1000).to_json())

    serial = [solve(s) for s in seeds]
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(solve, seeds))
    assert parallel == serial
    assert len({json.dumps(r["solution"]) for r in serial}) > 1  # the seeds differ
