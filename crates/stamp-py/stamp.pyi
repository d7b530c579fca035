"""Uncertainty-aware simultaneous task and motion planning for the PR2, from Python.

Task motion multigraphs with an MDP over plans' probability of feasibility (Şucan & Kavraki,
ICRA 2012), built from the Rust workspace with PyO3. The GIL is released while problems load,
plans are made and MDPs are solved, so threads run solves in parallel.
"""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_State = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

class StampError(ValueError):
    """Base class of every error the stamp module raises: bad input, not a bug."""

class ProblemError(StampError):
    """A problem file or TOML text that cannot be used."""

    path: str
    """The file named in the message (``<memory>`` for text)."""
    line: Optional[int]
    """1-based line at fault; None when the error has no position."""

class MdpError(StampError):
    """An MDP that cannot be built or solved (bad file, probabilities, gamma, solver)."""

class RobotError(StampError):
    """A robot description that cannot be loaded, or a state the robot model refuses."""

def selectors() -> List[str]:
    """The selector names ``Problem.solve`` accepts."""

def solvers() -> List[str]:
    """The solver names ``Mdp.solve`` accepts, ``"auto"`` first."""

class Problem:
    """A task and motion planning problem: world, robot, uncertainty map, task graph, parameters.

    Immutable; may be solved from many threads at once; pickles as its path or its text.
    """

    @staticmethod
    def load(path: _Path) -> "Problem":
        """Reads and resolves a problem file (TOML). Raises ``ProblemError``."""
    @staticmethod
    def from_toml(text: str, base_dir: Optional[_Path] = None) -> "Problem":
        """Resolves a problem from TOML text; relative paths are taken from ``base_dir``."""
    def solve(
        self,
        selector: Optional[str] = None,
        seed: Optional[int] = None,
        iterations: Optional[int] = None,
        dt: Optional[float] = None,
        max_time: Optional[float] = None,
    ) -> "Run":
        """Runs Algorithm 1 once (GIL released).

        ``selector`` and ``seed`` default to the problem file's (which default to ``"mdp"``
        and 1). ``iterations`` plans that many RRT-Connect iterations per slice instead of
        ``dt`` seconds, so a seed reproduces a run exactly. Bad arguments raise ``StampError``.
        """
    def robot_valid(self, q: _State) -> bool:
        """Whether full state ``q`` is within limits and free of world and self-collision."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def path(self) -> str:
        """The file the problem came from (``<memory>`` under ``base_dir`` for text)."""
    @property
    def initial_state(self) -> _F64:
        """The robot's initial full state, shape ``(len(joint_names),)``."""
    @property
    def joint_names(self) -> List[str]:
        """Names of the full state's coordinates, in state order."""
    @property
    def robot(self) -> "Robot": ...
    @property
    def selector(self) -> str:
        """The selector the problem file asks for."""
    @property
    def seed(self) -> int:
        """The seed the problem file gives."""

class Run:
    """One run of Algorithm 1. Picklable, every float exactly."""

    @property
    def solved(self) -> bool: ...
    @property
    def selector(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def metrics(self) -> Dict[str, Any]:
        """Keys as in ``stamp solve --json``: time, mem, pct, length, prob, slices, fallback,
        edges_tried, plans_found, selections, prob_with_priors, reroutes,
        pct_value_iteration."""
    @property
    def solution(self) -> Optional["Solution"]: ...
    def to_json(self) -> str:
        """Exactly what ``stamp solve --json`` prints for the same run."""

class Solution:
    """Motion plans that execute in sequence from the initial state to a goal."""

    @property
    def joint_names(self) -> List[str]:
        """The columns of every edge's ``states``."""
    @property
    def initial_state(self) -> _F64: ...
    @property
    def edges(self) -> List["Edge"]: ...
    @property
    def task_path(self) -> List[str]:
        """The task vertices passed, root first."""
    def __len__(self) -> int: ...

class Edge:
    """One motion plan of a solution."""

    @property
    def source(self) -> str: ...
    @property
    def target(self) -> str: ...
    @property
    def groups(self) -> List[str]:
        """The joint groups planned in."""
    @property
    def moved_joints(self) -> List[str]: ...
    @property
    def states(self) -> _F64:
        """Read-only float64 array of shape ``(n, len(joint_names))``."""
    @property
    def probability(self) -> float: ...
    @property
    def length(self) -> float: ...

class Mdp:
    """A finite MDP: named states (some terminal), named actions, sparse transitions."""

    @staticmethod
    def from_json(path_or_text: Union[_Path, str], strict: bool = False) -> "Mdp":
        """From the JSON form ``stamp mdp`` reads: a path, or the text (starting with ``{``)."""
    @staticmethod
    def from_transitions(
        num_states: int,
        transitions: npt.ArrayLike,
        terminal: Sequence[int] = (),
        strict: bool = False,
    ) -> "Mdp":
        """From an ``(n, 5)`` array of rows ``(state, action, next, p, reward)``."""
    @staticmethod
    def from_csr(
        transitions: Any,
        rewards: Any,
        row_state: npt.ArrayLike,
        terminal: Sequence[int] = (),
        strict: bool = False,
    ) -> "Mdp":
        """From SciPy CSR matrices of shape ``(state-action rows, num_states)``."""
    def solve(
        self,
        solver: str = "auto",
        gamma: Optional[float] = None,
        epsilon: Optional[float] = None,
        max_iterations: Optional[int] = None,
        strict: bool = False,
    ) -> "MdpSolution":
        """Maximises expected discounted reward (GIL released). ``strict`` raises ``MdpError``
        if an action's probabilities do not sum to 1 (otherwise they are normalised)."""
    @property
    def state_names(self) -> List[str]: ...
    @property
    def terminal(self) -> List[bool]: ...
    @property
    def num_states(self) -> int: ...
    @property
    def num_actions(self) -> int: ...
    @property
    def num_transitions(self) -> int: ...
    @property
    def is_acyclic(self) -> bool: ...
    @property
    def gamma(self) -> Optional[float]:
        """The discount factor the JSON file gives, if any."""

class MdpSolution:
    """Values, the greedy policy, and how the solver stopped."""

    @property
    def values(self) -> _F64:
        """V(s) per state index, shape ``(num_states,)``."""
    @property
    def policy(self) -> List[Optional[str]]:
        """The greedy action's name per state; None for terminal states."""
    @property
    def iterations(self) -> int: ...
    @property
    def converged(self) -> bool: ...
    @property
    def solver(self) -> str:
        """``"vi"``, ``"gs"``, ``"pi"`` or ``"dag"``."""
    @property
    def last_span(self) -> float: ...
    @property
    def state_names(self) -> List[str]: ...

class Robot:
    """A robot model from a URDF (and SRDF)."""

    @staticmethod
    def load(
        urdf: _Path,
        srdf: Optional[_Path] = None,
        package_path: Sequence[_Path] = (),
        allow_missing_meshes: bool = False,
    ) -> "Robot":
        """Loads a URDF (a ``.xacro`` one expanded by the ``xacro`` program on PATH) with an optional SRDF. Raises ``RobotError``."""
    @property
    def name(self) -> str: ...
    @property
    def joint_names(self) -> List[str]:
        """Names of the full state's coordinates: base_x, base_y, base_theta, then joints."""
    @property
    def limits(self) -> _F64:
        """``(lower, upper)`` per coordinate, shape ``(dim, 2)``, ±inf where unbounded."""
    @property
    def groups(self) -> Dict[str, "Group"]: ...
    @property
    def named_poses(self) -> Dict[str, Dict[str, _F64]]:
        """Group name → pose name → values in the group's coordinate order."""
    @property
    def warnings(self) -> List[str]: ...
    def default_state(self) -> _F64: ...
    def apply_named_pose(self, q: _State, group: str, name: str) -> _F64: ...
    def fk(self, q: _State) -> Dict[str, _F64]:
        """Every link's world pose: link name → 4×4 homogeneous matrix."""
    def in_collision(self, q: _State) -> bool:
        """Self-collision at ``q`` (against a world: ``Problem.robot_valid``)."""

class Group:
    """A joint group: the coordinates it spans and their limits."""

    @property
    def name(self) -> str: ...
    @property
    def joints(self) -> List[str]: ...
    @property
    def variables(self) -> List[str]: ...
    @property
    def indices(self) -> List[int]: ...
    @property
    def limits(self) -> _F64:
        """Shape ``(len(variables), 2)``."""
    @property
    def planning(self) -> bool: ...

def _restore_problem(
    path: _Path, text: Optional[str] = None, base_dir: Optional[_Path] = None
) -> Problem: ...
def _restore_run(state: Tuple[Any, ...]) -> Run: ...
