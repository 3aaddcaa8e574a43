"""Beam search on small synthetic deterministic MDPs (no robot, no simulator).

The MDPs are tables state -> transitions. In the random trees a state is the tuple of actions
taken from the root, so a plan's path equals its final state, and exhaustive enumeration of the
tree gives the optimum to compare against.
"""

from __future__ import annotations

import math
from collections.abc import Hashable

import numpy as np
import pytest

from quadclimb.highlevel.search import (
    DepthLog,
    LazyExpansion,
    Node,
    Proposal,
    SearchResult,
    Transition,
    beam_search,
    greedy_search,
)

DEAD = -1.0e3  # V̂ of a state from which no success is reachable (stands for -inf, which V̂ may not return)
FAIL_REWARD = 10.0  # failed moves pay MORE than any real move: the search must still never pick them


class TableMDP:
    """A deterministic MDP given as a table, recording every call the search makes."""

    def __init__(self, table: dict[Hashable, list[Transition]], values: dict[Hashable, float] | None = None):
        self.table = table
        self.values = values or {}
        self.expand_calls: list[list[Hashable]] = []
        self.value_calls: list[list[Hashable]] = []

    def expand(self, states: list[Hashable]) -> list[list[Transition]]:
        self.expand_calls.append(list(states))
        return [self.table.get(s, []) for s in states]

    def value(self, states: list[Hashable]) -> np.ndarray:
        self.value_calls.append(list(states))
        return np.array([self.values.get(s, 0.0) for s in states])


def random_tree(seed: int, branching: int = 3, depth: int = 4, p_fail: float = 0.2, p_goal: float = 0.2):
    """A random tree MDP: each action fails with p_fail, reaches the goal with p_goal, rewards N(0, 1)."""
    rng = np.random.default_rng(seed)
    table: dict[tuple[int, ...], list[Transition]] = {}
    frontier: list[tuple[int, ...]] = [()]
    for state in frontier:  # grows while iterating: breadth-first
        if len(state) == depth:
            continue
        transitions = []
        for a in range(branching):
            u = rng.random()
            reward = float(rng.normal())
            fail, goal = u < p_fail, p_fail <= u < p_fail + p_goal
            child = state + (a,)
            transitions.append(
                Transition(a, FAIL_REWARD if fail else reward, child, terminal=fail or goal, success=goal)
            )
            if not (fail or goal):
                frontier.append(child)
        table[state] = transitions
    return table


def exhaustive_optimum(table, gamma: float, max_depth: int) -> tuple[float, tuple] | None:
    """Best (discounted return, path) over all successful paths of at most max_depth actions."""
    best: list = [None]

    def rec(state, depth, g):
        for tr in table.get(state, []):
            g2 = g + gamma**depth * tr.reward
            if tr.success:
                if best[0] is None or g2 > best[0][0]:
                    best[0] = (g2, tr.state)
            elif not tr.terminal and depth + 1 < max_depth:
                rec(tr.state, depth + 1, g2)

    rec((), 0, 0.0)
    return best[0]


def optimal_values(table, gamma: float, max_depth: int) -> dict:
    """Depth-limited V*(s) of every open tree state (DEAD where no success is reachable)."""
    vstar: dict = {}

    def rec(state) -> float:
        best = -math.inf
        if len(state) < max_depth:
            for tr in table.get(state, []):
                if tr.success:
                    best = max(best, tr.reward)
                elif not tr.terminal:
                    best = max(best, tr.reward + gamma * rec(tr.state))
        vstar[state] = best
        return best

    rec(())
    return {s: (v if math.isfinite(v) else DEAD) for s, v in vstar.items()}


def all_open_nodes(table, gamma: float, values: dict):
    """(score, path) of every non-failed, non-terminal node including the root, generation order."""
    out = [(values.get((), 0.0), ())]
    level = [((), 0.0)]
    depth = 0
    while level:
        nxt = []
        for state, g in level:
            for tr in table.get(state, []):
                if tr.terminal:
                    continue
                g2 = g + gamma**depth * tr.reward
                out.append((g2 + gamma ** (depth + 1) * values.get(tr.state, 0.0), tr.state))
                nxt.append((tr.state, g2))
        level, depth = nxt, depth + 1
    return out


SEEDS = [0, 1, 2, 3, 4, 5, 6, 7]
GAMMA = 0.9
DEPTH = 4
FULL_WIDTH = 3**DEPTH  # >= the number of nodes on any level


def tree_with_optimum(seed):
    table = random_tree(seed)
    opt = exhaustive_optimum(table, GAMMA, DEPTH)
    assert opt is not None, f"seed {seed} has no reachable goal; pick seeds that do"
    return table, opt


def assert_same_result(a: SearchResult, b: SearchResult) -> None:
    assert a.best.path == b.best.path
    assert a.best.g == b.best.g and a.best.score == b.best.score
    assert (a.success, a.stop_reason, a.depth_reached) == (b.success, b.stop_reason, b.depth_reached)
    assert (a.n_expanded, a.n_expand_calls, a.n_generated, a.n_failed) == (
        b.n_expanded,
        b.n_expand_calls,
        b.n_generated,
        b.n_failed,
    )
    assert a.log == b.log
    assert [f.path for f in a.failures] == [f.path for f in b.failures]


# ---------------------------------------------------------------------------------------------
# Exactness against exhaustive search


@pytest.mark.parametrize("seed", SEEDS)
def test_full_width_without_heuristic_finds_the_optimum(seed):
    table, (g_opt, path_opt) = tree_with_optimum(seed)
    mdp = TableMDP(table)  # V̂ = 0
    res = beam_search((), mdp.expand, mdp.value, width=FULL_WIDTH, max_depth=DEPTH, gamma=GAMMA, prune=False)
    assert res.success and res.best.success
    assert res.best.path == path_opt
    assert res.best.g == pytest.approx(g_opt, abs=1e-12)
    assert res.best.score == res.best.g  # a success has no future


@pytest.mark.parametrize("seed", SEEDS)
def test_full_width_with_exact_value_finds_the_optimum_and_prunes(seed):
    table, (g_opt, path_opt) = tree_with_optimum(seed)
    vstar = optimal_values(table, GAMMA, DEPTH)
    assert vstar[()] == pytest.approx(g_opt, abs=1e-12)  # the test's own V* agrees with enumeration
    mdp = TableMDP(table, vstar)
    res = beam_search((), mdp.expand, mdp.value, width=FULL_WIDTH, max_depth=DEPTH, gamma=GAMMA)
    assert res.success and res.best.path == path_opt
    assert res.best.g == pytest.approx(g_opt, abs=1e-12)
    full = beam_search((), mdp.expand, mdp.value, width=FULL_WIDTH, max_depth=DEPTH, gamma=GAMMA, prune=False)
    assert full.best.path == path_opt
    # "prunes": strictly fewer expansions, and the log says nodes were cut (every seed here
    # has an early success that dominates part of the tree under V*).
    assert res.n_expanded < full.n_expanded
    assert sum(entry.n_pruned for entry in res.log) > 0 and res.stop_reason == "dominated"


@pytest.mark.parametrize("seed", SEEDS)
def test_without_pruning_a_full_width_result_does_not_depend_on_the_heuristic(seed):
    table, (g_opt, path_opt) = tree_with_optimum(seed)
    rng = np.random.default_rng(100 + seed)
    noisy = {s: float(rng.normal(scale=5.0)) for s in table}
    mdp = TableMDP(table, noisy)
    res = beam_search((), mdp.expand, mdp.value, width=FULL_WIDTH, max_depth=DEPTH, gamma=GAMMA, prune=False)
    assert res.best.path == path_opt


@pytest.mark.parametrize("seed", SEEDS)
def test_perfect_value_makes_greedy_optimal(seed):
    table, (g_opt, path_opt) = tree_with_optimum(seed)
    mdp = TableMDP(table, optimal_values(table, GAMMA, DEPTH))
    res = beam_search((), mdp.expand, mdp.value, width=1, max_depth=DEPTH, gamma=GAMMA)
    assert res.success and res.best.path == path_opt
    assert res.best.g == pytest.approx(g_opt, abs=1e-12)
    assert all(len(batch) == 1 for batch in mdp.expand_calls)
    gr = greedy_search((), mdp.expand, mdp.value, max_depth=DEPTH, gamma=GAMMA)
    assert gr.best.path == path_opt


def misleading_mdp() -> tuple[dict, dict]:
    """root -lure(+1)-> L -(+0.1, goal)   : return 1 + 0.9*0.1 = 1.09
    root -good(+0)-> G -(+3, goal)      : return 0.9*3 = 2.7
    V̂ says L is worth 5 and G nothing, so eq. 7 walks into the lure."""
    table = {
        "root": [Transition("lure", 1.0, "L"), Transition("good", 0.0, "G")],
        "L": [Transition("x", 0.1, "L-goal", terminal=True, success=True)],
        "G": [Transition("y", 3.0, "G-goal", terminal=True, success=True)],
    }
    return table, {"L": 5.0, "G": 0.0}


def test_misleading_value_fools_greedy_but_not_a_wider_beam():
    table, misleading = misleading_mdp()

    def run(values, width=None):
        m = TableMDP(table, values)
        if width is None:
            return greedy_search("root", m.expand, m.value, max_depth=3, gamma=GAMMA)
        return beam_search("root", m.expand, m.value, width=width, max_depth=3, gamma=GAMMA)

    narrow = run(misleading, width=1)
    assert narrow.success and narrow.best.path == ("lure", "x")
    assert narrow.best.g == pytest.approx(1.09)
    assert run(misleading).best.path == ("lure", "x")  # greedy eq. 7
    wide = run(misleading, width=2)
    assert wide.success and wide.best.path == ("good", "y")
    assert wide.best.g == pytest.approx(2.7)
    assert run({"L": 0.1, "G": 3.0}).best.path == ("good", "y")  # exact V̂: greedy is right


# ---------------------------------------------------------------------------------------------
# Greedy is beam width 1


def one_step_lookahead_walk(table, values: dict, gamma: float, max_depth: int) -> list:
    """The test's own eq. 7 without pruning: from each state move to the open child with the
    highest R(s, a) + γ V̂(s') (first on ties); the states it expands, in order."""
    state, expanded = (), []
    for _ in range(max_depth):
        expanded.append(state)
        open_children = [tr for tr in table.get(state, []) if not tr.terminal]
        if not open_children:
            break
        best = open_children[0]
        for tr in open_children[1:]:
            if tr.reward + gamma * values.get(tr.state, 0.0) > best.reward + gamma * values.get(best.state, 0.0):
                best = tr
        state = best.state
    return expanded


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("prune", [True, False])
def test_greedy_equals_beam_width_one(seed, prune):
    table = random_tree(seed)
    rng = np.random.default_rng(200 + seed)
    noisy = {s: float(rng.normal(scale=2.0)) for s in table}
    m1, m2 = TableMDP(table, noisy), TableMDP(table, noisy)
    b = beam_search((), m1.expand, m1.value, width=1, max_depth=DEPTH, gamma=GAMMA, prune=prune)
    g = greedy_search((), m2.expand, m2.value, max_depth=DEPTH, gamma=GAMMA, prune=prune)
    # greedy_search is implemented as beam_search(width=1): this part checks only that it
    # forwards its arguments. The walk below is an independent eq. 7 to compare against.
    assert_same_result(b, g)
    assert m1.expand_calls == m2.expand_calls and m1.value_calls == m2.value_calls
    if not prune:
        walk = one_step_lookahead_walk(table, noisy, GAMMA, DEPTH)
        assert len(walk) > 1, "the walk never left the root: nothing compared"
        assert m2.expand_calls == [[s] for s in walk]


# ---------------------------------------------------------------------------------------------
# Failures, success depth, partial plans


@pytest.mark.parametrize("seed", SEEDS)
def test_failed_transitions_are_never_expanded_nor_returned(seed):
    table = random_tree(seed)
    failed_states = {tr.state for trs in table.values() for tr in trs if tr.failed}
    assert failed_states  # the random trees do contain failures (each paying FAIL_REWARD)
    for width in (1, 3, FULL_WIDTH):
        mdp = TableMDP(table)
        res = beam_search((), mdp.expand, mdp.value, width=width, max_depth=DEPTH, gamma=GAMMA, prune=False)
        expanded = {s for batch in mdp.expand_calls for s in batch}
        assert not expanded & failed_states
        assert not {s for batch in mdp.value_calls for s in batch} & failed_states
        assert not res.best.failed
        assert all(not tr.terminal for tr in res.best.transitions[:-1])
        assert all(f.failed for f in res.failures) and res.n_failed == len(res.failures)
        assert sum(entry.n_failed for entry in res.log) == res.n_failed
    full = [f.state for f in res.failures]
    assert set(full) == failed_states  # full width records every failure of the tree


def test_a_lucrative_failure_never_beats_a_poor_success():
    table = {
        "root": [
            Transition("crash", 100.0, "crashed", terminal=True),
            Transition("step", -1.0, "goal", terminal=True, success=True),
        ]
    }
    mdp = TableMDP(table)
    res = beam_search("root", mdp.expand, mdp.value, max_depth=5, gamma=GAMMA)
    assert res.success and res.best.path == ("step",) and res.best.g == -1.0
    assert [f.path for f in res.failures] == [("crash",)]
    assert res.stop_reason == "exhausted"


def test_when_every_move_fails_the_plan_is_the_empty_root():
    table = {"root": [Transition(a, 100.0, f"crash{a}", terminal=True) for a in range(3)]}
    mdp = TableMDP(table, {"root": 2.5})
    res = beam_search("root", mdp.expand, mdp.value, max_depth=5, gamma=GAMMA)
    assert not res.success and res.best.path == () and res.best.depth == 0 and res.best.score == 2.5
    assert res.n_failed == 3 and res.stop_reason == "exhausted" and res.n_expand_calls == 1


def shallow_and_deep() -> dict:
    """a0: goal at depth 1, return 1; a1 then b0: goal at depth 2, return 0.9*5 = 4.5."""
    return {
        "root": [
            Transition("a0", 1.0, "A0", terminal=True, success=True),
            Transition("a1", 0.0, "A1"),
        ],
        "A1": [Transition("b0", 5.0, "B0", terminal=True, success=True)],
    }


def test_deeper_higher_return_success_beats_shallow_one():
    table = shallow_and_deep()
    # No pruning: every success is generated and the highest return wins.
    mdp = TableMDP(table)
    res = beam_search("root", mdp.expand, mdp.value, max_depth=4, gamma=GAMMA, prune=False)
    assert res.success and res.best.path == ("a1", "b0") and res.best.g == pytest.approx(4.5)
    # Pruning with a V̂ that does not underestimate: A1's score 0.9*5 > 1 keeps it alive.
    mdp = TableMDP(table, {"A1": 5.0})
    res = beam_search("root", mdp.expand, mdp.value, max_depth=4, gamma=GAMMA)
    assert res.best.path == ("a1", "b0") and res.log[0].best_success_g == 1.0
    # The documented limit of the rule: with V̂ = 0, A1 scores 0 <= 1 and is pruned.
    mdp = TableMDP(table)
    res = beam_search("root", mdp.expand, mdp.value, max_depth=4, gamma=GAMMA)
    assert res.best.path == ("a0",) and res.stop_reason == "dominated" and res.n_expand_calls == 1
    assert res.log[0].n_pruned == 1 and res.log[0].beam_size == 0


def test_equal_returns_keep_the_first_success_found():
    table = {
        "root": [Transition("a", 1.0, "A"), Transition("b", 2.0, "goal-b", terminal=True, success=True)],
        "A": [Transition("c", 1.0, "goal-c", terminal=True, success=True)],
    }
    mdp = TableMDP(table, {"A": 1.0})  # A's score 2 = the depth-1 success: A is pruned, b stays
    res = beam_search("root", mdp.expand, mdp.value, max_depth=4, gamma=1.0)
    assert res.best.path == ("b",) and res.stop_reason == "dominated"
    res = beam_search("root", mdp.expand, mdp.value, max_depth=4, gamma=1.0, prune=False)
    assert res.best.path == ("b",)  # ("a", "c") also returns 2, but was found later


@pytest.mark.parametrize("seed", SEEDS[:4])
def test_no_goal_within_max_depth_returns_the_best_partial_plan(seed):
    table = random_tree(seed, p_goal=0.0)
    rng = np.random.default_rng(300 + seed)
    values = {s: float(rng.normal()) for s in table}
    mdp = TableMDP(table, values)
    res = beam_search((), mdp.expand, mdp.value, width=FULL_WIDTH, max_depth=DEPTH, gamma=GAMMA)
    assert not res.success and not res.best.terminal
    candidates = all_open_nodes(table, GAMMA, values)
    best_score = max(score for score, _ in candidates)
    assert res.best.score == pytest.approx(best_score, abs=1e-12)
    assert res.best.path == next(path for score, path in candidates if score == pytest.approx(best_score, abs=1e-12))
    assert all(entry.best_success_g is None for entry in res.log)


def test_goal_beyond_max_depth_gives_a_partial_plan_of_max_depth():
    chain = {f"s{k}": [Transition("fwd", 1.0, f"s{k + 1}"), Transition("back", -1.0, f"s{k}b")] for k in range(5)}
    chain["s5"] = [Transition("fwd", 1.0, "goal", terminal=True, success=True)]
    mdp = TableMDP(chain)
    res = beam_search("s0", mdp.expand, mdp.value, width=2, max_depth=3, gamma=GAMMA)
    assert not res.success and res.stop_reason == "max_depth" and res.depth_reached == 3
    assert res.best.path == ("fwd", "fwd", "fwd") and res.best.state == "s3"
    assert res.best.g == pytest.approx(1 + GAMMA + GAMMA**2)
    deeper = beam_search("s0", mdp.expand, mdp.value, width=2, max_depth=6, gamma=GAMMA)
    assert deeper.success and deeper.best.path == ("fwd",) * 6


def test_max_depth_zero_returns_the_root_without_expanding():
    mdp = TableMDP(shallow_and_deep(), {"root": 0.7})
    res = beam_search("root", mdp.expand, mdp.value, max_depth=0, gamma=GAMMA)
    assert res.best.path == () and res.best.score == 0.7 and not res.success
    assert mdp.expand_calls == [] and res.n_expand_calls == 0 and res.stop_reason == "max_depth"


# ---------------------------------------------------------------------------------------------
# Batching, determinism, tie breaking


@pytest.mark.parametrize("seed", SEEDS[:4])
def test_expand_is_called_once_per_depth_with_the_whole_beam(seed):
    table = random_tree(seed, p_goal=0.05)
    rng = np.random.default_rng(400 + seed)
    mdp = TableMDP(table, {s: float(rng.normal()) for s in table})
    beams: list[tuple[int, tuple[Node, ...], Node]] = []
    width = 4
    res = beam_search((), mdp.expand, mdp.value, width=width, max_depth=DEPTH, gamma=GAMMA,
                      on_depth=lambda d, beam, best: beams.append((d, beam, best)))
    assert [d for d, _, _ in beams] == [entry.depth for entry in res.log] == list(range(1, len(res.log) + 1))
    assert mdp.expand_calls[0] == [()]
    assert len(mdp.expand_calls) == res.n_expand_calls
    # each call after the first takes exactly the beam kept at the previous depth, in rank order
    for call, (_, beam, _) in zip(mdp.expand_calls[1:], beams):
        assert call == [n.state for n in beam]
    assert all(len(call) <= width for call in mdp.expand_calls)
    assert res.n_expanded == sum(len(call) for call in mdp.expand_calls)
    assert res.n_generated == sum(len(table.get(s, [])) for call in mdp.expand_calls for s in call)
    # V̂: one call for the root, then one batch per depth with open children, never a terminal state
    assert mdp.value_calls[0] == [()]
    assert len(mdp.value_calls) <= 1 + res.n_expand_calls
    terminal_states = {tr.state for trs in table.values() for tr in trs if tr.terminal}
    valued = {s for call in mdp.value_calls for s in call}
    assert len(valued) > 1 and not valued & terminal_states
    for _, beam, best in beams:
        scores = [n.score for n in beam]
        assert scores == sorted(scores, reverse=True) and len(beam) <= width
        assert all(n.depth == len(n.path) for n in beam)
    assert [entry.beam_size for entry in res.log] == [len(beam) for _, beam, _ in beams]
    assert [entry.best_score for entry in res.log] == [best.score for _, _, best in beams]


@pytest.mark.parametrize("seed", SEEDS[:4])
def test_two_runs_give_identical_results(seed):
    table = random_tree(seed)
    rng = np.random.default_rng(500 + seed)
    values = {s: float(rng.normal()) for s in table}
    runs = []
    for _ in range(2):
        mdp = TableMDP(table, values)
        runs.append((beam_search((), mdp.expand, mdp.value, width=3, max_depth=DEPTH, gamma=GAMMA), mdp))
    (a, ma), (b, mb) = runs
    assert_same_result(a, b)
    assert ma.expand_calls == mb.expand_calls and ma.value_calls == mb.value_calls


def test_ties_go_to_the_better_ranked_parent_then_the_lower_action_index():
    # gamma = 1 so that g's tie exactly. Depth 1: "hi" (2) ranks before "lo" (1).
    # Depth 2: hi->x and lo->y both have g = 2; hi's child must come first although "lo" was
    # listed first by the root and "x" > "y" would sort the other way.
    table = {
        "root": [Transition("lo", 1.0, "LO"), Transition("hi", 2.0, "HI")],
        "LO": [Transition("y", 1.0, "LOy"), Transition("y2", 1.0, "LOy2")],
        "HI": [Transition("x", 0.0, "HIx"), Transition("x2", -5.0, "HIx2")],
    }
    seen = []
    mdp = TableMDP(table)
    beam_search("root", mdp.expand, mdp.value, width=3, max_depth=2, gamma=1.0,
                on_depth=lambda d, beam, best: seen.append([n.path for n in beam]))
    assert seen[0] == [("hi",), ("lo",)]
    assert seen[1] == [("hi", "x"), ("lo", "y"), ("lo", "y2")]  # same parent: lower action index first
    seen.clear()
    res = beam_search("root", TableMDP(table).expand, TableMDP(table).value, width=2, max_depth=2, gamma=1.0,
                      on_depth=lambda d, beam, best: seen.append([n.path for n in beam]))
    assert seen[1] == [("hi", "x"), ("lo", "y")]
    # No success: the best partial plan; HI (depth 1) and HI->x both score 2, the first generated wins.
    assert not res.success and res.best.path == ("hi",)
    # Equal scores at the root: the first action wins.
    flat = {"root": [Transition(a, 1.0, a) for a in "abc"]}
    res = beam_search("root", TableMDP(flat).expand, TableMDP(flat).value, width=2, max_depth=1, gamma=1.0)
    assert res.best.path == ("a",)


# ---------------------------------------------------------------------------------------------
# Input checks


def test_bad_inputs_are_rejected():
    with pytest.raises(ValueError, match="terminal"):
        Transition("a", 1.0, "s", terminal=False, success=True)
    with pytest.raises(ValueError, match="finite"):
        Transition("a", math.nan, "s")
    mdp = TableMDP(shallow_and_deep())
    with pytest.raises(ValueError, match="width"):
        beam_search("root", mdp.expand, mdp.value, width=0, max_depth=2, gamma=GAMMA)
    with pytest.raises(ValueError, match="gamma"):
        beam_search("root", mdp.expand, mdp.value, max_depth=2, gamma=1.5)
    with pytest.raises(ValueError, match="expand"):
        beam_search("root", lambda states: [], mdp.value, max_depth=2, gamma=GAMMA)
    with pytest.raises(ValueError, match="shape"):
        beam_search("root", mdp.expand, lambda states: np.zeros(len(states) + 1), max_depth=2, gamma=GAMMA)
    with pytest.raises(ValueError, match="non-finite"):
        beam_search("root", mdp.expand, lambda states: np.full(len(states), np.nan), max_depth=2, gamma=GAMMA)
    with pytest.raises(TypeError, match="Transition"):
        beam_search("root", lambda states: [[("a", 1.0, "s")]], mdp.value, max_depth=2, gamma=GAMMA)


def test_log_entries_are_plain_records():
    mdp = TableMDP(shallow_and_deep(), {"A1": 5.0})
    res = beam_search("root", mdp.expand, mdp.value, max_depth=4, gamma=GAMMA)
    assert res.log[0] == DepthLog(depth=1, beam_size=1, n_generated=2, n_failed=0, n_success=1, n_pruned=0,
                                  best_score=1.0, best_success_g=1.0)
    assert res.log[1].best_success_g == pytest.approx(4.5) and res.log[1].beam_size == 0
    assert res.stop_reason == "exhausted" and res.depth_reached == 2


# ---------------------------------------------------------------------------------------------
# Lazy expansion: simulate in predicted order, stop when nothing unsimulated can matter


class LazyTable:
    """A TableMDP seen through `LazyExpansion`: `estimate(state, transition)` predicts Q̂ from the
    true transition (so tests control how good the prediction is); `screen` names actions whose
    transition is known without simulating. Records every simulated pair."""

    def __init__(self, mdp: TableMDP, estimate, screen=frozenset(), margin=1.0, batch=1):
        self.mdp, self.estimate, self.screen = mdp, estimate, screen
        self.simulated: list[tuple] = []
        self.lazy = LazyExpansion(self.propose, self.simulate, margin=margin, batch=batch)

    def propose(self, states):
        out = []
        for s in states:
            props = []
            for tr in self.mdp.table.get(s, []):
                if (s, tr.action) in self.screen:
                    props.append(Proposal(tr.action, known=Transition(tr.action, -5.0, tr.state, terminal=True)))
                else:
                    props.append(Proposal(tr.action, self.estimate(s, tr)))
            out.append(props)
        return out

    def simulate(self, pairs):
        self.simulated.extend(pairs)
        by_action = {}
        for s, a in pairs:
            by_action[(s, a)] = next(tr for tr in self.mdp.table[s] if tr.action == a)
        return [by_action[p] for p in pairs]


def true_q(values):
    def estimate(state, tr):
        return tr.reward + (0.0 if tr.terminal else GAMMA * values.get(tr.state, 0.0))
    return estimate


@pytest.mark.parametrize("seed", SEEDS)
def test_lazy_with_infinite_margin_is_the_exhaustive_search(seed):
    table, _ = tree_with_optimum(seed)
    values = optimal_values(table, GAMMA, DEPTH)
    exhaustive = beam_search((), TableMDP(table, values).expand, TableMDP(table, values).value, width=2, max_depth=DEPTH, gamma=GAMMA)
    wrong = LazyTable(TableMDP(table, values), lambda s, tr: -float(len(s)), margin=math.inf, batch=2)
    lazy = beam_search((), wrong.lazy, TableMDP(table, values).value, width=2, max_depth=DEPTH, gamma=GAMMA)
    assert_same_result(lazy, exhaustive)
    assert lazy.n_skipped == 0 and len(wrong.simulated) == exhaustive.n_generated


@pytest.mark.parametrize("seed", SEEDS)
def test_lazy_with_exact_predictions_keeps_the_plan_and_simulates_less(seed):
    table, _ = tree_with_optimum(seed)
    values = optimal_values(table, GAMMA, DEPTH)
    exhaustive = beam_search((), TableMDP(table, values).expand, TableMDP(table, values).value, width=2, max_depth=DEPTH, gamma=GAMMA)
    exact = LazyTable(TableMDP(table, values), true_q(values), margin=0.0, batch=1)
    lazy = beam_search((), exact.lazy, TableMDP(table, values).value, width=2, max_depth=DEPTH, gamma=GAMMA)
    assert lazy.best.path == exhaustive.best.path and lazy.best.g == exhaustive.best.g
    assert len(exact.simulated) + lazy.n_skipped == exhaustive.n_generated
    assert len(exact.simulated) < exhaustive.n_generated  # width 2 of 3 actions: something is spared
    assert lazy.n_skipped == sum(d.n_skipped for d in lazy.log) > 0


def test_lazy_simulates_in_predicted_order_and_stops_at_the_margin():
    # Four open children scoring a = b = c = 1 and d = 3; the prediction ranks them c > b > a > d.
    kids = {name: Transition(name, 1.0 if name != "d" else 3.0, name) for name in "abcd"}
    table = {"root": [kids[n] for n in "abcd"]}
    predicted = {"a": 0.5, "b": 0.9, "c": 1.0, "d": 0.1}

    def run(margin):
        lt = LazyTable(TableMDP(table, {}), lambda s, tr: predicted[tr.action], margin=margin, batch=1)
        res = beam_search("root", lt.lazy, TableMDP(table, {}).value, width=2, max_depth=1, gamma=GAMMA)
        return [a for _, a in lt.simulated], res

    # The first round simulates `width` = 2 (c, b: both score 1). Margin 0.5: a could reach at
    # most 0.5 + 0.5 = 1, not above the second-best simulated, so the depth stops.
    simulated, res = run(0.5)
    assert simulated == ["c", "b"] and res.n_skipped == 2
    assert res.best.path == ("b",)  # equal scores: generation order among the simulated children
    # Margin 3: a (0.5 + 3) and then d (0.1 + 3) might beat 1, so both are simulated, and the
    # mispredicted best child is found.
    simulated, res = run(3.0)
    assert simulated == ["c", "b", "a", "d"] and res.n_skipped == 0
    assert res.best.path == ("d",)


def test_known_transitions_are_failures_never_simulated():
    kids = [Transition(a, 1.0, a) for a in "abc"]
    table = {"root": kids}
    lt = LazyTable(TableMDP(table, {}), lambda s, tr: 1.0, screen={("root", "b")}, margin=0.0, batch=3)
    res = beam_search("root", lt.lazy, TableMDP(table, {}).value, width=3, max_depth=1, gamma=GAMMA)
    assert [a for _, a in lt.simulated] == ["a", "c"]
    assert [f.path for f in res.failures] == [("b",)]
    assert res.n_known == 1 and res.log[0].n_known == 1 and res.n_failed == 1


def test_lazy_stops_when_no_prediction_can_beat_the_incumbent():
    # Depth 1: a success worth 5 and two open children predicted (and truly) far below it.
    table = {"root": [Transition("goal", 5.0, "g", terminal=True, success=True),
                      Transition("x", 0.0, "x"), Transition("y", 0.0, "y")]}
    predicted = {"goal": 5.0, "x": 0.0, "y": -1.0}
    lt = LazyTable(TableMDP(table, {}), lambda s, tr: predicted[tr.action], margin=1.0, batch=1)
    res = beam_search("root", lt.lazy, TableMDP(table, {}).value, width=1, max_depth=1, gamma=GAMMA)
    assert [a for _, a in lt.simulated] == ["goal"]  # x at 0 + 1 cannot beat 5
    assert res.success and res.n_skipped == 2
    unpruned = LazyTable(TableMDP(table, {}), lambda s, tr: predicted[tr.action], margin=1.0, batch=1)
    beam_search("root", unpruned.lazy, TableMDP(table, {}).value, width=1, max_depth=1, gamma=GAMMA, prune=False)
    assert [a for _, a in unpruned.simulated] == ["goal", "x"]  # without pruning, the beam needs one open child


def test_lazy_expansion_rejects_bad_settings():
    with pytest.raises(ValueError, match="margin"):
        LazyExpansion(lambda s: [], lambda p: [], margin=-1.0)
    with pytest.raises(ValueError, match="batch"):
        LazyExpansion(lambda s: [], lambda p: [], batch=0)


def deferred_tree(seed: int, p_check_fails: float = 0.4):
    """A random tree whose every non-failed move has a check deferred to `confirm` (failing with
    `p_check_fails`, as a robust plan's move may fail in a perturbed world): the table with every
    check made (the eager search's), the table with those moves provisional, and confirm()."""
    rng = np.random.default_rng(1000 + seed)
    eager_table = random_tree(seed, branching=4, depth=5)
    values = {s: float(rng.normal()) for s in eager_table}
    deferred_table: dict = {}
    final: dict = {}
    for state, transitions in eager_table.items():
        eager_row, deferred_row = [], []
        for tr in transitions:
            if tr.failed:
                eager_row.append(tr)
                deferred_row.append(tr)
                continue
            provisional = Transition(tr.action, tr.reward, tr.state, tr.terminal, tr.success, provisional=True)
            outcome = Transition(tr.action, -3.0, tr.state, terminal=True) if rng.random() < p_check_fails else tr
            final[id(provisional)] = outcome
            eager_row.append(outcome)
            deferred_row.append(provisional)
        eager_table[state], deferred_table[state] = eager_row, deferred_row
    confirmed: list = []

    def confirm(transitions):
        confirmed.extend(transitions)
        return [final[id(t)] for t in transitions]

    return eager_table, deferred_table, values, confirm, confirmed


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("width", [1, 2, 3])
def test_deferred_checks_give_the_search_that_checks_every_child(seed, width):
    eager_table, deferred_table, values, confirm, confirmed = deferred_tree(seed)
    eager = beam_search((), TableMDP(eager_table, values).expand, TableMDP(eager_table, values).value, width=width,
                        max_depth=5, gamma=GAMMA)
    deferred = beam_search((), TableMDP(deferred_table, values).expand, TableMDP(deferred_table, values).value, width=width,
                           max_depth=5, gamma=GAMMA, confirm=confirm)
    assert deferred.success == eager.success and deferred.best.path == eager.best.path and deferred.best.g == eager.best.g
    assert [(d.depth, d.beam_size, d.best_score, d.best_success_g) for d in deferred.log] == \
        [(d.depth, d.beam_size, d.best_score, d.best_success_g) for d in eager.log]
    assert deferred.stop_reason == eager.stop_reason
    assert not any(t.provisional for t in deferred.best.transitions)
    provisional = sum(t.provisional for row in deferred_table.values() for t in row)
    assert len(confirmed) <= provisional and len({id(t) for t in confirmed}) == len(confirmed)  # each judged once


def test_deferred_checks_judge_only_the_children_that_can_enter_the_beam():
    # Four open children scored 4 > 3 > 2 > 1 (V̂ 0): with width 2 the best two are judged; the
    # best fails, so the third is judged next, and the last never is.
    kids = [Transition(a, r, a, provisional=True) for a, r in zip("abcd", (4.0, 3.0, 2.0, 1.0))]
    failing = {"a"}
    judged: list[list[str]] = []

    def confirm(transitions):
        judged.append([t.action for t in transitions])
        return [Transition(t.action, -5.0, t.state, terminal=True) if t.action in failing else
                Transition(t.action, t.reward, t.state) for t in transitions]

    table = {"root": kids}
    res = beam_search("root", TableMDP(table, {}).expand, TableMDP(table, {}).value, width=2, max_depth=1, gamma=GAMMA,
                      confirm=confirm)
    assert judged == [["a", "b"], ["c"]]
    assert [f.path for f in res.failures] == [("a",)] and res.best.path == ("b",)
    with pytest.raises(ValueError, match="confirm"):
        beam_search("root", TableMDP(table, {}).expand, TableMDP(table, {}).value, width=2, max_depth=1, gamma=GAMMA)
