"""stamp.Mdp and stamp.MdpSolution: the JSON form of `stamp mdp` (same results, same messages),
transition rows, SciPy CSR matrices, solvers and errors."""

import json

import numpy as np
import pytest

import stamp
from conftest import FIXTURES

MDPS = sorted((FIXTURES / "mdp").glob("*.json"))


@pytest.mark.parametrize("path", MDPS, ids=lambda p: p.stem)
@pytest.mark.parametrize("solver", ["auto", "vi", "gs", "pi"])
def test_json_mdps_solve_as_the_command_does(cli, path, solver):
    status, stdout, stderr = cli("mdp", path, "--solver", solver, "--json")
    assert status == 0, stderr
    expected = json.loads(stdout)
    mdp = stamp.Mdp.from_json(path)
    result = mdp.solve(solver=solver)
    assert result.values.dtype == np.float64 and result.values.shape == (mdp.num_states,)
    assert dict(zip(mdp.state_names, result.values.tolist())) == expected["values"]
    assert dict(zip(mdp.state_names, result.policy)) == expected["policy"]
    assert result.iterations == expected["iterations"]
    assert result.converged == expected["converged"]
    assert result.solver == expected["solver"]
    assert result.state_names == mdp.state_names


def test_json_text_reads_like_the_file():
    path = FIXTURES / "mdp" / "detour.json"
    from_text = stamp.Mdp.from_json(path.read_text())
    from_file = stamp.Mdp.from_json(str(path))
    assert from_text.gamma == from_file.gamma == 0.95
    assert np.array_equal(from_text.solve().values, from_file.solve().values)
    assert from_file.is_acyclic and from_file.terminal.count(True) == 2
    assert (from_file.num_states, from_file.num_actions) == (5, 4)
    assert from_file.num_transitions == 8


@pytest.mark.parametrize(
    "text, needle",
    [
        ('{"states": ["a"], "terminal": ["b"]}', "\"terminal\" names unknown state 'b'"),
        ('{"states": ["a", "a"]}', "duplicate state name 'a'"),
        ('{"states": ["a"], "oops": 1}', "unknown field"),
        ('{"states": ["a", "b"], "terminal": ["b"], "actions": [{"state": "a", "name": "x", '
         '"outcomes": [{"to": "b", "p": -1, "reward": 0}]}]}', "not a finite number >= 0"),
        ("{not json", "key must be a string"),
    ],
)
def test_bad_json_raises_mdp_error_with_the_commands_message(cli, tmp_path, text, needle):
    bad = tmp_path / "bad.json"
    bad.write_text(text)
    with pytest.raises(stamp.MdpError, match=needle) as caught:
        stamp.Mdp.from_json(bad)
    assert isinstance(caught.value, stamp.StampError)
    status, _, stderr = cli("mdp", bad)
    assert status == 2
    assert stderr.strip() == f"stamp: {caught.value}"


def test_strict_refuses_rows_that_do_not_sum_to_one(cli):
    path = FIXTURES / "mdp" / "detour.json"
    with pytest.raises(stamp.MdpError, match="strict") as caught:
        stamp.Mdp.from_json(path, strict=True)
    _, _, stderr = cli("mdp", path, "--strict")
    assert stderr.strip() == f"stamp: {caught.value}"
    mdp = stamp.Mdp.from_json(path)
    with pytest.raises(stamp.MdpError) as at_solve:
        mdp.solve(strict=True)
    assert str(at_solve.value) == str(caught.value)
    rows = [(0, 0, 1, 0.5, 0.0)]
    with pytest.raises(stamp.MdpError, match="sum to 0.5"):
        stamp.Mdp.from_transitions(2, rows, terminal=[1]).solve(strict=True)
    exact = stamp.Mdp.from_transitions(2, [(0, 0, 1, 1.0, 0.0)], terminal=[1], strict=True)
    assert exact.solve(strict=True).converged


def test_a_missing_file_raises_mdp_error(tmp_path):
    with pytest.raises(stamp.MdpError, match="cannot read"):
        stamp.Mdp.from_json(tmp_path / "absent.json")


def chain_rows():
    # state 0: action 0 → 1 (p .5, r 1) or 2 (p .5, r 0); action 1 → 2 (r 5); state 1: → 2 (r 2)
    return [
        (0, 0, 1, 0.5, 1.0),
        (0, 0, 2, 0.5, 0.0),
        (0, 1, 2, 1.0, 5.0),
        (1, 0, 2, 1.0, 2.0),
    ]


def test_transition_rows_build_an_mdp():
    mdp = stamp.Mdp.from_transitions(3, np.array(chain_rows()), terminal=[2])
    assert mdp.state_names == ["0", "1", "2"]
    assert mdp.terminal == [False, False, True]
    result = mdp.solve(gamma=1.0)
    assert result.solver == "dag" and result.converged
    assert result.values.tolist() == [5.0, 2.0, 0.0]
    assert result.policy == ["1", "0", None]
    # Plain lists of tuples work as well as arrays.
    same = stamp.Mdp.from_transitions(3, chain_rows(), terminal=[2]).solve(gamma=1.0)
    assert same.values.tolist() == result.values.tolist()


@pytest.mark.parametrize(
    "rows, terminal, needle",
    [
        ([(0, 0, 3, 1.0, 0.0)], [2], "next state 3 is out of range"),
        ([(0, 0.5, 1, 1.0, 0.0)], [2], "action 0.5 is not a non-negative integer"),
        ([(0, 0, 1, float("nan"), 0.0)], [1, 2], "probability NaN"),
        ([(0, 0, 1, 1.0, float("inf"))], [1, 2], "not finite"),
        ([(0, 0, 1, 1.0)], [2], "5 columns"),
        ([(0, 0, 1, 1.0, 0.0)], [7], "terminal state 7 is out of range"),
        ([(0, 0, 1, 1.0, 0.0)], [2], "non-terminal state '1' (index 1) has no actions"),
        ([(2, 0, 1, 1.0, 0.0), (0, 0, 2, 1.0, 0.0)], [2], "terminal"),
    ],
)
def test_bad_rows_raise_mdp_error(rows, terminal, needle):
    with pytest.raises(stamp.MdpError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        stamp.Mdp.from_transitions(3, rows, terminal=terminal)


def test_a_ragged_or_non_numeric_array_raises_not_crashes():
    with pytest.raises((TypeError, ValueError)):
        stamp.Mdp.from_transitions(3, [(0, 0, 1), (0, 0, 1, 1.0, 0.0)])
    with pytest.raises((TypeError, ValueError)):
        stamp.Mdp.from_transitions(3, [("a", 0, 1, 1.0, 0.0)])


def test_csr_matrices_build_the_same_mdp():
    sparse = pytest.importorskip("scipy.sparse")
    # Rows: (state 0, action 0), (state 0, action 1), (state 1, action 0).
    p = sparse.csr_matrix(np.array([[0, 0.5, 0.5], [0, 0, 1.0], [0, 0, 1.0]]))
    r = sparse.csr_matrix(np.array([[0, 1.0, 0], [0, 0, 5.0], [0, 0, 2.0]]))
    mdp = stamp.Mdp.from_csr(p, r, row_state=[0, 0, 1], terminal=[2])
    rows = stamp.Mdp.from_transitions(3, chain_rows(), terminal=[2])
    for solver in ["auto", "vi", "pi"]:
        a, b = mdp.solve(solver=solver, gamma=0.9), rows.solve(solver=solver, gamma=0.9)
        assert a.values.tolist() == b.values.tolist()
        assert a.policy == b.policy
    with pytest.raises(stamp.MdpError, match="CSR"):
        stamp.Mdp.from_csr(p.tocoo(), r, row_state=[0, 0, 1], terminal=[2])
    with pytest.raises(stamp.MdpError, match="row_state"):
        stamp.Mdp.from_csr(p, r, row_state=[0, 1], terminal=[2])
    stray = sparse.csr_matrix(np.array([[9.0, 1.0, 0], [0, 0, 5.0], [0, 0, 2.0]]))
    with pytest.raises(stamp.MdpError, match="do not store"):
        stamp.Mdp.from_csr(p, stray, row_state=[0, 0, 1], terminal=[2])


def test_solver_errors_and_caps():
    assert stamp.solvers() == ["auto", "vi", "gs", "pi", "dag"]
    mdp = stamp.Mdp.from_json(FIXTURES / "mdp" / "retry-loop.json")
    assert not mdp.is_acyclic
    with pytest.raises(stamp.MdpError, match="acyclic"):
        mdp.solve(solver="dag")
    with pytest.raises(stamp.MdpError, match="unknown solver 'simplex'"):
        mdp.solve(solver="simplex")
    with pytest.raises(stamp.MdpError, match="gamma"):
        mdp.solve(gamma=1.5)
    with pytest.raises(stamp.MdpError, match="gamma"):
        mdp.solve(gamma=float("nan"))
    with pytest.raises(stamp.MdpError, match="epsilon"):
        mdp.solve(epsilon=0.0)
    capped = mdp.solve(solver="vi", max_iterations=1, epsilon=1e-12)
    assert not capped.converged and capped.iterations == 1
    assert capped.last_span > 0
