"""Times pymdptoolbox's ValueIteration on an MDP written by the `export_tmm_mdp` example.

    cargo run --release -p mdp --example export_tmm_mdp -- DIR 100000 acyclic
    python3 crates/mdp/examples/pymdptoolbox_compare.py DIR [RUNS]

Reads DIR/transitions.csv (`action,from,to,probability`) and DIR/rewards.csv (`from,action,
expected reward`) into one scipy CSR matrix per action and a dense S x A reward array, then runs
`mdptoolbox.mdp.ValueIteration` with gamma = 0.95, epsilon = 0.01 and prints the best time of
RUNS runs (default 3), the iteration count and V(v0).

Two adjustments make pymdptoolbox 4.0b3 usable at this size: its input check densifies sparse
matrices under current numpy (tens of GiB at 100 000 states), so it is skipped (the rows are
normalised by construction); and its `_boundIter`, run at construction when gamma < 1, is
O(S^2 A) dense work, so the object is built with gamma = 1 and gamma, the threshold and the
iteration cap are set before `run()`. Only `run()` is timed, as the Rust side times only the
solve of the validated in-memory MDP.
"""

import sys
import time

import numpy as np
import scipy.sparse as sp
import mdptoolbox.mdp
import mdptoolbox.util

GAMMA = 0.95
EPSILON = 0.01


def load(directory):
    t = np.loadtxt(f"{directory}/transitions.csv", delimiter=",", ndmin=2)
    r = np.loadtxt(f"{directory}/rewards.csv", delimiter=",", ndmin=2)
    states = int(max(t[:, 1].max(), t[:, 2].max())) + 1
    actions = int(t[:, 0].max()) + 1
    transitions = []
    for a in range(actions):
        rows = t[t[:, 0] == a]
        transitions.append(
            sp.csr_matrix(
                (rows[:, 3], (rows[:, 1].astype(np.int64), rows[:, 2].astype(np.int64))),
                shape=(states, states),
            )
        )
    rewards = np.zeros((states, actions))
    rewards[r[:, 0].astype(np.int64), r[:, 1].astype(np.int64)] = r[:, 2]
    return transitions, rewards


def run_once(transitions, rewards):
    mdptoolbox.util.check = lambda *_: None  # see the module docstring
    vi = mdptoolbox.mdp.ValueIteration(transitions, rewards, 1.0, EPSILON, 10_000)
    vi.discount = GAMMA
    vi.thresh = EPSILON * (1 - GAMMA) / GAMMA
    vi.max_iter = 10_000
    started = time.perf_counter()
    vi.run()
    return time.perf_counter() - started, vi


def main():
    directory = sys.argv[1]
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    transitions, rewards = load(directory)
    nnz = sum(m.nnz for m in transitions)
    print(f"{rewards.shape[0]} states, {rewards.shape[1]} actions, {nnz} stored entries")
    best, vi = min((run_once(transitions, rewards) for _ in range(runs)), key=lambda x: x[0])
    print(
        f"pymdptoolbox ValueIteration: best of {runs} {best * 1e3:.1f} ms, "
        f"{vi.iter} iterations, V(v0) = {vi.V[0]:.4f}"
    )


if __name__ == "__main__":
    main()
