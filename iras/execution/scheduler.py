"""The paper's scheduling rule over the prior_to network (Sec. VIII, item 4).

An action with no prior_to predecessor among the actions still to run is ready. Among the
ready actions, the one that precedes the largest number of actions (its descendants in the
prior_to partial order) runs first. The paper leaves further ties open; iras breaks them
against sensing actions (``defer``: a part is located as late as possible, when it is needed,
so motions before cannot invalidate what was seen), then by plan order, so the schedule is
deterministic. Executed actions are deleted from the network.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Sequence

import networkx as nx

from iras.errors import IrasError


class CyclicOrder(IrasError):
    """The prior_to relation has a cycle, so no action can run first."""

    def __init__(self, cycle: list[tuple[str, str]]):
        self.cycle = cycle
        super().__init__(f"prior_to has a cycle: {' < '.join(a for a, _ in cycle)}")


def order_graph(actions: Sequence[str], prior_to: Iterable[tuple[str, str]]) -> nx.DiGraph:
    """Return the prior_to network as a DAG over ``actions`` (edges a → b: a before b).

    Pairs naming actions not in ``actions`` (already executed) are dropped.

    Raises:
        CyclicOrder: the pairs contain a cycle.
    """
    g = nx.DiGraph()
    g.add_nodes_from(actions)
    live = set(actions)
    g.add_edges_from((a, b) for a, b in prior_to if a in live and b in live)
    try:
        cycle = nx.find_cycle(g)
    except nx.NetworkXNoCycle:
        return g
    raise CyclicOrder([(str(a), str(b)) for a, b in cycle])


def ready(actions: Sequence[str], prior_to: Iterable[tuple[str, str]]) -> list[str]:
    """Actions with no prior_to predecessor among ``actions``, in plan order."""
    g = order_graph(actions, prior_to)
    return [a for a in actions if g.in_degree(a) == 0]


def select_next(
    actions: Sequence[str], prior_to: Iterable[tuple[str, str]], defer: Collection[str] = ()
) -> str:
    """Return the action to run next by the paper's rule.

    Args:
        actions: ids of the actions still to run, in plan order.
        prior_to: pairs ``(a, b)``: a must run before b.
        defer: ids that lose ties (sensing actions).

    Raises:
        IrasError: no action is left.
        CyclicOrder: the order has a cycle.
    """
    if not actions:
        raise IrasError("no action left to schedule")
    g = order_graph(actions, prior_to)
    position = {a: i for i, a in enumerate(actions)}
    candidates = [a for a in actions if g.in_degree(a) == 0]
    return max(
        candidates,
        key=lambda a: (len(nx.descendants(g, a)), a not in defer, -position[a]),
    )


def schedule(
    actions: Sequence[str], prior_to: Iterable[tuple[str, str]], defer: Collection[str] = ()
) -> list[str]:
    """The whole order in which :func:`select_next` would run ``actions`` if nothing changed."""
    pairs = list(prior_to)
    left = list(actions)
    order: list[str] = []
    while left:
        nxt = select_next(left, pairs, defer)
        order.append(nxt)
        left.remove(nxt)
    return order
