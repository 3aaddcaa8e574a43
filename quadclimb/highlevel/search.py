"""Beam search over a deterministic MDP, guided by a value estimate (paper section IV-A, IV-C).

The footstep planner picks a sequence of actions maximising the discounted return
Σ_k γ^k R(s_k, a_k) (section IV-A). Eq. 7 is the one-step lookahead a = argmax R(s, a) + γ V̂(s');
the paper does better with a multi-step lookahead, a beam search of width 10 over 15 discrete
actions, with the deterministic simulator expanding nodes and the learned V̂ as the heuristic for
the unexplored future. This module is that search and nothing else: it knows nothing about robots
or simulators. States are opaque objects the caller's two functions understand:

- ``expand(states) -> list[list[Transition]]`` takes the WHOLE beam at once, so the caller can run
  the simulator for every node in parallel workers (this module never starts a process);
- ``value(states) -> np.ndarray`` scores a batch of states with V̂.

Scores. A node at depth d (the root has d = 0) carries g = Σ_{k<d} γ^k r_k, the discounted reward
of its path. Its score estimates the return of the best plan through it:

- open (non-terminal) node: score = g + γ^d V̂(state);
- successful terminal node (goal reached): score = g, there is no future;
- failed terminal node (the move failed): kept only as a record in ``SearchResult.failures``; it is
  never expanded, never enters the beam and is never returned as a plan, whatever its reward.

One depth of the search. Expand the beam in one ``expand`` call; children are generated in the
order (rank of the parent in the beam, position of the action in the parent's transition list).
Every successful child is a candidate for the incumbent (best successful plan); every open child
is a candidate for the next beam. The next beam is the ``width`` open children with the highest
score, sorted by score, descending; ties keep generation order (a stable sort), so among equal
scores the child of the better-ranked parent wins, then the lower action position. The incumbent
changes only to a success with a strictly higher g, so among equal returns the first one found
(shallower, then generation order) wins.

Stopping rule (exact). With ``prune=True`` (default) a node enters the next beam only if its score
is strictly greater than the incumbent's g: under the score's own estimate it cannot lead to a
better plan otherwise. The search stops when the beam is empty (every open child was dominated,
or there was no open child) or when depth ``max_depth`` has been generated. The rule keeps the
optimum when V̂ never underestimates V* (an admissible heuristic, as in A*); with an
underestimating V̂ (V̂ = 0 and positive rewards, say) it may stop at a shallow success whose
return a deeper plan would beat. ``prune=False`` disables it: the search then runs until the beam
is empty or ``max_depth``, and returns the highest-return success generated.

Lazy expansion (`LazyExpansion` in place of ``expand``). Simulating a child is what costs; a
caller that can estimate a child's one-step value Q̂(s, a) ≈ R(s, a) + γ V̂(s') cheaply (from
kinematics, say) passes ``propose(states)`` (per state, a `Proposal` per action: the action and
Q̂, or a transition already known without simulating, such as a screened-out failure) and
``simulate(pairs)`` (the transitions of (state, action) pairs, in order). A depth then simulates
the candidates in descending predicted score g + γ^d Q̂, ``batch`` at a time, and stops once no
unsimulated candidate could matter, by its prediction plus ``margin`` (the allowance for a
prediction that is too pessimistic): when ``width`` simulated open children score at least that,
or (pruning) when it does not beat the incumbent's g. The simulated and known children then go
through the same selection as above, in generation order, so with ``margin=inf`` the lazy search
returns exactly what the exhaustive one does. Unsimulated candidates are counted as skipped.

Deferred checks (``confirm``). A child can be costly to judge in full (the planner's robust plans
run every reached move again in perturbed worlds) while most children never matter: only the
``width`` best open ones enter the beam. ``expand`` may then return a transition marked
``provisional``, as it will be if the deferred check passes, and ``confirm(transitions)`` returns
the final one: the same transition, or a failure. A depth confirms every provisional success,
then the open children in the order the beam is chosen, ``width`` at a time less those already
final, until the ``width`` best open children are final (pruned or not). The beam, the incumbent,
the best partial plan and the stop reason are then exactly those of confirming every child (a
child that stays provisional scores no higher than any kept), provided V̂ of a state does not
depend on which other states share its batch; only the failures never confirmed are missing from
``failures`` and the counts.

Result. The best plan is the incumbent if a success was found; otherwise the best partial plan:
the open node (the root included) with the highest score among all generated, ties to the first
generated. A failed node is never the plan; with every move failing the plan is the empty root.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

import numpy as np

S = TypeVar("S")

__all__ = [
    "ConfirmFn",
    "DepthLog",
    "ExpandFn",
    "LazyExpansion",
    "Node",
    "OnDepthFn",
    "Proposal",
    "ProposeFn",
    "SearchInterrupted",
    "SearchResult",
    "SimulateFn",
    "Transition",
    "ValueFn",
    "beam_search",
    "greedy_search",
]


@dataclass(frozen=True, eq=False)
class Transition(Generic[S]):
    """The result of taking ``action`` in a node's state: F(s, a) and R(s, a).

    ``terminal`` means the node must not be expanded further; it is either a success (the goal is
    reached, ``success=True``) or a failure (``success=False``, e.g. the low-level move failed).
    ``info`` carries whatever the caller wants in the plan report (reward parts, move time, ...).
    ``provisional``: the transition as it will be if a check the caller deferred passes (module
    docstring, "Deferred checks"); ``confirm`` settles it, into this one or a failure.
    Compared by identity (``eq=False``): states and info may hold numpy arrays.
    """

    action: Any
    reward: float
    state: S
    terminal: bool = False
    success: bool = False
    info: Mapping[str, Any] = field(default_factory=dict)
    provisional: bool = False

    def __post_init__(self) -> None:
        if self.success and not self.terminal:
            raise ValueError(f"Transition(action={self.action!r}): success=True requires terminal=True")
        if not math.isfinite(float(self.reward)):
            raise ValueError(f"Transition(action={self.action!r}): reward must be finite, got {self.reward!r}")

    @property
    def failed(self) -> bool:
        """A terminal transition that did not reach the goal."""
        return self.terminal and not self.success


@dataclass(frozen=True, eq=False)
class Node(Generic[S]):
    """A search node, parent-free: it carries its whole path.

    ``g`` is the discounted reward of the path, Σ_k γ^k r_k; ``score`` the estimated return of the
    best plan through the node (see the module docstring); ``path`` the actions and
    ``transitions`` the transitions taken from the root (empty for the root).
    """

    state: S
    depth: int
    g: float
    path: tuple[Any, ...]
    transitions: tuple[Transition[S], ...]
    score: float

    @property
    def actions(self) -> tuple[Any, ...]:
        """Alias of ``path``: the plan's actions in order."""
        return self.path

    @property
    def terminal(self) -> bool:
        return bool(self.transitions) and self.transitions[-1].terminal

    @property
    def success(self) -> bool:
        return bool(self.transitions) and self.transitions[-1].success

    @property
    def failed(self) -> bool:
        return bool(self.transitions) and self.transitions[-1].failed


@dataclass(frozen=True, eq=False)
class Proposal:
    """An action the lazy search may simulate: ``estimate`` is Q̂(s, a), the predicted
    R(s, a) + γ V̂(s') (R alone for a child predicted terminal), in reward units. ``known`` is a
    transition already known without simulating (a screened-out failure): it becomes a child as it
    is and ``estimate`` is unused."""

    action: Any
    estimate: float = 0.0
    known: Transition[Any] | None = None


ProposeFn = Callable[[list[Any]], Sequence[Sequence[Proposal]]]
SimulateFn = Callable[[list[tuple[Any, Any]]], Sequence[Transition[Any]]]


@dataclass(frozen=True)
class LazyExpansion:
    """``expand`` for a search that simulates only the children that can matter (module
    docstring): ``propose(states)`` -> per state its Proposals; ``simulate(pairs)`` -> the
    Transition of each (state, action) pair, same order, one call per round of ``batch``
    pairs (the first round simulates at least ``width``)."""

    propose: ProposeFn
    simulate: SimulateFn
    margin: float = 1.0
    batch: int = 10

    def __post_init__(self) -> None:
        if not self.margin >= 0.0:
            raise ValueError(f"margin must be >= 0, got {self.margin!r}")
        if int(self.batch) != self.batch or self.batch < 1:
            raise ValueError(f"batch must be an integer >= 1, got {self.batch!r}")


@dataclass(frozen=True)
class DepthLog:
    """What happened when the nodes of ``depth`` were generated.

    ``beam_size`` is the size of the beam kept at this depth (after pruning); ``best_score`` the
    score of the best plan so far (the incumbent's g once a success exists); ``best_success_g``
    the incumbent's g, or None. ``n_known`` counts the children known without simulating
    (screened), ``n_skipped`` the candidates a lazy expansion left unsimulated (0 otherwise).
    """

    depth: int
    beam_size: int
    n_generated: int
    n_failed: int
    n_success: int
    n_pruned: int
    best_score: float
    best_success_g: float | None
    n_known: int = 0
    n_skipped: int = 0


@dataclass(frozen=True, eq=False)
class SearchResult(Generic[S]):
    """Outcome of a search.

    ``best`` is the plan (incumbent success, else best partial plan); ``n_expanded`` counts the
    nodes passed to ``expand`` over all calls, ``n_expand_calls`` the calls; ``n_generated`` the
    transitions returned; ``depth_reached`` the deepest depth generated; ``stop_reason`` one of
    ``"max_depth"``, ``"dominated"`` (the last beam was emptied by pruning), ``"exhausted"`` (no
    open child left), ``"interrupted"`` (see `SearchInterrupted`); ``failures`` every failed
    node, in generation order. ``n_skipped``: candidates a lazy expansion never simulated;
    ``n_known``: children known without simulating (both 0 for an exhaustive search).
    """

    success: bool
    best: Node[S]
    n_expanded: int
    n_expand_calls: int
    n_generated: int
    n_failed: int
    depth_reached: int
    stop_reason: str
    log: tuple[DepthLog, ...]
    failures: tuple[Node[S], ...]
    n_skipped: int = 0
    n_known: int = 0


class SearchInterrupted(KeyboardInterrupt):
    """A KeyboardInterrupt (Ctrl-C, or SIGTERM turned into one) that arrived during a search.

    ``result`` is the search as it stood when interrupted: ``best`` chosen by the usual rule (the
    incumbent, else the best open node) among the nodes of the depths already generated, and
    ``stop_reason`` ``"interrupted"``. Being a KeyboardInterrupt, it stops a caller that does not
    look for it like any Ctrl-C.
    """

    def __init__(self, result: SearchResult[Any]):
        super().__init__("search interrupted")
        self.result = result


ExpandFn = Callable[[list[Any]], Sequence[Sequence[Transition[Any]]]]
ConfirmFn = Callable[[list[Transition[Any]]], Sequence[Transition[Any]]]
ValueFn = Callable[[list[Any]], Any]
OnDepthFn = Callable[[int, tuple[Node[Any], ...], Node[Any]], None]


def _check_args(width: int, max_depth: int, gamma: float) -> None:
    if int(width) != width or width < 1:
        raise ValueError(f"width must be an integer >= 1, got {width!r}")
    if int(max_depth) != max_depth or max_depth < 0:
        raise ValueError(f"max_depth must be an integer >= 0, got {max_depth!r}")
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma must be in [0, 1], got {gamma!r}")


def _values(value: ValueFn, states: list[Any]) -> np.ndarray:
    """One batched call to V̂, checked: shape (n,), finite."""
    v = np.asarray(value(states), dtype=float)
    if v.shape != (len(states),):
        raise ValueError(f"value() returned shape {v.shape} for {len(states)} states, expected ({len(states)},)")
    if not np.all(np.isfinite(v)):
        raise ValueError("value() returned a non-finite value")
    return v


def _expand(parents: Sequence[Node[Any]], expand: ExpandFn, value: ValueFn, gamma: float) -> list[Node[Any]]:
    """Expand ``parents`` (all at the same depth) in one ``expand`` call and score the children.

    Children come back in generation order: (parent rank, action position). V̂ is evaluated in one
    batch over the open children only (terminal children have no future).
    """
    out = expand([p.state for p in parents])
    if len(out) != len(parents):
        raise ValueError(f"expand() returned {len(out)} transition lists for {len(parents)} states")
    pairs = [(parent, tr) for parent, transitions in zip(parents, out) for tr in transitions]
    return _children(pairs, value, gamma)


def _settle(parents: Sequence[Node[Any]], children: list[Node[Any]], confirm: ConfirmFn, width: int,
            gamma: float) -> list[Node[Any]]:
    """`children` (generation order) with every provisional child that can change the depth's
    outcome confirmed (module docstring, "Deferred checks"): the successes, then the open children
    in the order the beam is chosen in, until the `width` best open ones are final (those pruning
    will drop too, so that the search stops for the same reason). A child confirmed keeps its
    score when it stays what it was; one that fails is a failed node, scored as `_children`
    scores it."""
    children = list(children)
    by_path = {p.path: p for p in parents}  # parent of a child: its path less the last action

    def confirm_all(indices: list[int]) -> None:
        finals = confirm([children[i].transitions[-1] for i in indices])
        if len(finals) != len(indices):
            raise ValueError(f"confirm() returned {len(finals)} transitions for {len(indices)}")
        for i, tr in zip(indices, finals):
            child = children[i]
            if tr.provisional or tr.action != child.path[-1]:
                raise ValueError("confirm() must return the final transition of each one given, in order")
            parent = by_path[child.path[:-1]]
            if tr.terminal == child.terminal and tr.success == child.success and float(tr.reward) == float(child.transitions[-1].reward):
                children[i] = Node(tr.state, child.depth, child.g, child.path, parent.transitions + (tr,), child.score)
            else:
                if not tr.failed:
                    raise ValueError("confirm() may only turn a provisional transition into itself or a failure")
                g = parent.g + gamma**parent.depth * float(tr.reward)
                children[i] = Node(tr.state, child.depth, g, child.path, parent.transitions + (tr,), g)

    successes = [i for i, c in enumerate(children) if c.success and c.transitions[-1].provisional]
    if successes:
        confirm_all(successes)
    open_indices = [i for i, c in enumerate(children) if not c.terminal]
    scores = np.array([children[i].score for i in open_indices], dtype=float)
    order = [open_indices[k] for k in np.argsort(-scores, kind="stable")]  # the beam's own order
    while True:
        selected = [i for i in order if not children[i].terminal][:width]
        todo = [i for i in selected if children[i].transitions[-1].provisional]
        if not todo:
            return children
        confirm_all(todo)


def _children(pairs: Sequence[tuple[Node[Any], Transition[Any]]], value: ValueFn, gamma: float) -> list[Node[Any]]:
    """The scored child node of each (parent, transition), in order; V̂ in one batch over the open
    ones."""
    for _, tr in pairs:
        if not isinstance(tr, Transition):
            raise TypeError(f"expand() must return Transition objects, got {type(tr).__name__}")
    open_states = [tr.state for _, tr in pairs if not tr.terminal]
    v = _values(value, open_states) if open_states else np.empty(0)
    children: list[Node[Any]] = []
    k = 0
    for parent, tr in pairs:
        g = parent.g + gamma**parent.depth * float(tr.reward)  # the step taken at depth d is weighted γ^d
        if tr.terminal:
            score = g
        else:
            score = g + gamma ** (parent.depth + 1) * float(v[k])
            k += 1
        children.append(
            Node(
                state=tr.state,
                depth=parent.depth + 1,
                g=g,
                path=parent.path + (tr.action,),
                transitions=parent.transitions + (tr,),
                score=score,
            )
        )
    return children


def _expand_lazily(
    parents: Sequence[Node[Any]],
    lazy: LazyExpansion,
    value: ValueFn,
    gamma: float,
    width: int,
    incumbent_g: float | None,
    prune: bool,
) -> tuple[list[Node[Any]], int, int]:
    """One depth of lazy expansion (module docstring): the children simulated or known, in
    generation order, the number known without simulating and the number skipped. With
    ``prune``, a candidate that cannot beat ``incumbent_g`` (or a success found on the way) by its
    prediction plus the margin is not worth simulating."""
    proposals = lazy.propose([p.state for p in parents])
    if len(proposals) != len(parents):
        raise ValueError(f"propose() returned {len(proposals)} proposal lists for {len(parents)} states")
    known: list[tuple[int, Node[Any], Transition[Any]]] = []
    pending: list[tuple[int, Node[Any], Proposal]] = []  # (generation index, parent, proposal)
    index = 0
    for parent, props in zip(parents, proposals):
        for prop in props:
            if not isinstance(prop, Proposal):
                raise TypeError(f"propose() must return Proposal objects, got {type(prop).__name__}")
            if prop.known is not None:
                known.append((index, parent, prop.known))
            else:
                if not math.isfinite(float(prop.estimate)):
                    raise ValueError(f"Proposal(action={prop.action!r}): estimate must be finite, got {prop.estimate!r}")
                pending.append((index, parent, prop))
            index += 1
    predicted = np.array([parent.g + gamma**parent.depth * float(prop.estimate) for _, parent, prop in pending])
    order = np.argsort(-predicted, kind="stable")  # best prediction first, ties in generation order
    made: list[tuple[int, Node[Any]]] = [(i, c) for (i, _, _), c in zip(known, _children([(p, t) for _, p, t in known], value, gamma))]
    best_success = incumbent_g
    for i, child in made:
        if child.success and (best_success is None or child.g > best_success):
            best_success = child.g
    open_scores: list[float] = []
    done = 0
    while done < len(order):
        size = max(lazy.batch, width) if done == 0 else lazy.batch
        chosen = [pending[j] for j in order[done : done + size]]
        done += len(chosen)
        transitions = lazy.simulate([(parent.state, prop.action) for _, parent, prop in chosen])
        if len(transitions) != len(chosen):
            raise ValueError(f"simulate() returned {len(transitions)} transitions for {len(chosen)} pairs")
        for (i, _, _), child in zip(chosen, _children([(parent, tr) for (_, parent, _), tr in zip(chosen, transitions)], value, gamma)):
            made.append((i, child))
            if child.success:
                if best_success is None or child.g > best_success:
                    best_success = child.g
            elif not child.failed:
                open_scores.append(child.score)
        if done < len(order):
            bar = float(predicted[order[done]]) + lazy.margin  # the best any unsimulated child may reach
            enough = len(open_scores) >= width and sorted(open_scores, reverse=True)[width - 1] >= bar
            dominated = prune and best_success is not None and bar <= best_success
            if enough or dominated:
                break
    made.sort(key=lambda item: item[0])
    return [c for _, c in made], len(known), len(order) - done


def _root(root_state: Any, value: ValueFn) -> Node[Any]:
    return Node(state=root_state, depth=0, g=0.0, path=(), transitions=(), score=float(_values(value, [root_state])[0]))


def beam_search(
    root_state: S,
    expand: ExpandFn | LazyExpansion,
    value: ValueFn,
    width: int = 10,
    *,
    max_depth: int,
    gamma: float,
    prune: bool = True,
    on_depth: OnDepthFn | None = None,
    confirm: ConfirmFn | None = None,
) -> SearchResult[S]:
    """Beam search maximising the discounted return, V̂ as heuristic (paper IV-C; rules in the
    module docstring).

    Args:
        root_state: the state the plan starts from (never terminal).
        expand: ``expand(states)`` -> one list of Transitions per state, same order; called once
            per depth with the whole beam. Or a `LazyExpansion`: simulate only the children
            that can matter (module docstring).
        value: ``value(states)`` -> V̂ of each state, shape (n,), in reward units; called once for
            the root and once per depth on the open children.
        width: beam width (paper: 10). Width 1 is the greedy eq. 7 policy; a wider beam recovers
            from a misleading V̂ at the cost of ``width`` times more expansions per depth.
        max_depth: the longest plan considered, in actions (footsteps).
        gamma: discount factor in [0, 1].
        prune: drop beam nodes whose score does not beat the best success found (stopping rule).
        on_depth: progress callback ``on_depth(depth, beam, best)`` after each depth, with the new
            beam and the current best plan.
        confirm: ``confirm(transitions)`` -> the final transition of each provisional one, same
            order (module docstring, "Deferred checks"); None: ``expand`` returns none.

    Returns:
        A SearchResult; ``best.path`` is the plan.
    """
    _check_args(width, max_depth, gamma)
    root = _root(root_state, value)
    beam: tuple[Node[S], ...] = (root,)
    incumbent: Node[S] | None = None
    best_partial = root
    failures: list[Node[S]] = []
    log: list[DepthLog] = []
    n_expanded = n_calls = n_generated = n_skipped = n_known = 0
    depth_reached = 0
    n_pruned = 0

    def result(stop_reason: str) -> SearchResult[S]:
        return SearchResult(
            success=incumbent is not None,
            best=incumbent if incumbent is not None else best_partial,
            n_expanded=n_expanded,
            n_expand_calls=n_calls,
            n_generated=n_generated,
            n_failed=len(failures),
            depth_reached=depth_reached,
            stop_reason=stop_reason,
            log=tuple(log),
            failures=tuple(failures),
            n_skipped=n_skipped,
            n_known=n_known,
        )

    try:
        for depth in range(1, max_depth + 1):
            if not beam:
                break
            if isinstance(expand, LazyExpansion):
                incumbent_g = None if incumbent is None else incumbent.g
                children, depth_known, depth_skipped = _expand_lazily(beam, expand, value, gamma, width, incumbent_g, prune)
            else:
                children, depth_known, depth_skipped = _expand(beam, expand, value, gamma), 0, 0
            if any(c.transitions[-1].provisional for c in children):
                if confirm is None:
                    raise ValueError("expand() returned provisional transitions, but the search has no confirm()")
                children = _settle(beam, children, confirm, width, gamma)
            n_known += depth_known
            n_skipped += depth_skipped
            n_expanded += len(beam)
            n_calls += 1
            n_generated += len(children)
            depth_reached = depth
            open_children: list[Node[S]] = []
            n_success = 0
            for c in children:  # generation order, so strict '>' keeps the first of equals
                if c.failed:
                    failures.append(c)
                elif c.success:
                    n_success += 1
                    if incumbent is None or c.g > incumbent.g:
                        incumbent = c
                else:
                    open_children.append(c)
                    if c.score > best_partial.score:
                        best_partial = c
            scores = np.array([c.score for c in open_children], dtype=float)
            order = np.argsort(-scores, kind="stable")[:width]
            selected = [open_children[i] for i in order]
            if prune and incumbent is not None:
                kept = [c for c in selected if c.score > incumbent.g]
            else:
                kept = selected
            n_pruned = len(selected) - len(kept)
            beam = tuple(kept)
            best = incumbent if incumbent is not None else best_partial
            log.append(
                DepthLog(
                    depth=depth,
                    beam_size=len(beam),
                    n_generated=len(children),
                    n_failed=sum(c.failed for c in children),
                    n_success=n_success,
                    n_pruned=n_pruned,
                    best_score=best.score,
                    best_success_g=None if incumbent is None else incumbent.g,
                    n_known=depth_known,
                    n_skipped=depth_skipped,
                )
            )
            if on_depth is not None:
                on_depth(depth, beam, best)
    except KeyboardInterrupt:
        raise SearchInterrupted(result("interrupted")) from None
    if beam:
        return result("max_depth")
    return result("dominated" if n_pruned > 0 else "exhausted")


def greedy_search(
    root_state: S,
    expand: ExpandFn | LazyExpansion,
    value: ValueFn,
    *,
    max_depth: int,
    gamma: float,
    prune: bool = True,
    on_depth: OnDepthFn | None = None,
) -> SearchResult[S]:
    """The one-step lookahead of eq. 7, applied repeatedly: from the current state take
    argmax_a R(s, a) + γ V̂(s') over the open children (first action on ties), remembering the best
    success seen. That is exactly ``beam_search`` with ``width=1``, so it is one."""
    return beam_search(root_state, expand, value, 1, max_depth=max_depth, gamma=gamma, prune=prune, on_depth=on_depth)
