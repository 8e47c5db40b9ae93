"""The uncertainty reasoning's part of the execution context (:class:`UncertaintyContext`, a
base of :class:`~iras.execution.session.Execution`): the checks an executor asks for, the grasp
rankings the execution planner asks for, the strategies noted, and what a user's action leaves
of the boxes. The boxes themselves are :mod:`iras.execution.uncertainty`'s."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from iras.execution.builtin import BUILTIN_EXECUTORS
from iras.execution.uncertainty import CheckRecord
from iras.geometry import grasp_by_id
from iras.geometry.mates import mated_pose
from iras.planning.plan import PlannedAction

if TYPE_CHECKING:
    from iras.execution.uncertainty import UncertaintyTracker


class UncertaintyContext:
    """Mixed into :class:`~iras.execution.session.Execution`, which provides ``unc`` (the
    tracker, None with the reasoning off), ``res``, ``belief``, ``cell_model``, ``timing``
    and ``log``."""

    unc: UncertaintyTracker | None
    res: Any
    belief: Any
    cell_model: Any

    def timing(self, what: str) -> Any:  # provided by Execution
        raise NotImplementedError

    def log(self, text: str) -> None:  # provided by Execution
        raise NotImplementedError

    def uncertainty_check(self, kind: str, action: PlannedAction, *args) -> CheckRecord | None:
        """Evaluate ``action``'s ``uncertainty_check(Kind, Args)`` term (Fig. 5) when the
        reasoning is on: the executor passes what ``kind`` needs (``pickup``: part, grasp,
        T_world_part; ``fixture``: part, grasp, fixture pose; ``assemble``: held, base,
        mate), and the template's declared kind must be it (a user's executor may call this
        for its own action with one of the three). The record is logged and kept (the
        caller adds the strategy of a failed one). None when the reasoning is off or the
        template declares ``uncertainty_check(none, _)``."""
        if self.unc is None:
            return None
        term = action.uncertainty_check
        declared = str(term[1]) if isinstance(term, tuple) and len(term) > 1 else str(term)
        if declared == "none":
            return None  # the action's template (a user's rule file) declares no check
        if declared != kind:
            rec = CheckRecord(
                action.text,
                kind,
                skipped=f"the template declares uncertainty_check({declared}, ...), "
                f"which the {action.name} executor does not evaluate",
            )
            self.res.uncertainty_checks.append(rec.as_dict())
            self.log(f"     {rec.line()}")
            return rec
        fn: Callable[..., CheckRecord] = {
            "pickup": self.unc.check_pickup,
            "fixture": self.unc.check_fixture,
            "assemble": self.unc.check_assemble,
        }[kind]
        with self.timing("uncertainty"):
            rec = fn(action.text, *args)
        self.res.uncertainty_checks.append(rec.as_dict())
        self.log(f"     {rec.line()}")
        return rec

    def grasps_failing_next_check(self, consumer, part: str, grasp_ids) -> set[str]:
        """Of ``grasp_ids`` (pickups of ``part`` from where it lies), those with which the
        uncertainty check of ``consumer`` (an assemble of ``part``) is predicted to fail;
        empty when the reasoning is off, the consumer is no such assemble or a box is
        unknown."""
        if self.unc is None or consumer is None or consumer.name != "assemble":
            return set()
        if str(consumer.args[0]) != part:
            return set()
        base, mate = str(consumer.args[1]), mated_pose(str(consumer.args[2]))
        model = self.belief.models[part]
        T = self.belief[part].T_world_part
        out: set[str] = set()
        if T is None:
            return out
        with self.timing("uncertainty"):
            for g in grasp_ids:
                grasp = grasp_by_id(model, g)
                pred = self.unc.predicted_mate_after_pickup(part, base, mate, model, grasp, T)
                if pred is not None and not pred.holds:
                    out.add(g)
        return out

    def grasps_unsafe_to_pick(self, part: str, grasp_ids) -> set[str]:
        """Of ``grasp_ids``, those whose pickup of ``part`` from where it lies eq. 11 does
        not guarantee even with the jaws opened as wide as the gripper opens; empty when the
        reasoning is off or the part's box is unknown."""
        if self.unc is None:
            return set()
        pb = self.unc.parts.get(part)
        T = self.belief[part].T_world_part
        if pb is None or pb.state != "table" or T is None:
            return set()
        from iras.uncertainty import check, pickup_condition

        model = self.belief.models[part]
        widest = float(self.cell_model.gripper.max_opening)
        box = pb.box | self.unc.grip
        out: set[str] = set()
        with self.timing("uncertainty"):
            for g in grasp_ids:
                grasp = grasp_by_id(model, g)
                if widest <= grasp.width:
                    out.add(g)
                    continue
                cond = pickup_condition(T, grasp.T_part_tcp, grasp.width, widest)
                if not check(cond, box).holds:
                    out.add(g)
        return out

    def note_strategy(self, rec: CheckRecord, strategy: str) -> None:
        """Record the reduction strategy chosen for a failed check (trace and JSON)."""
        rec.strategy = strategy
        self.res.uncertainty_checks[-1] = rec.as_dict()
        self.log(f"     uncertainty {rec.kind}: strategy {strategy}")

    def _uncertainty_after(self, executor, a: PlannedAction) -> None:
        """After a user's action: its executor's ``uncertainty_effect`` updates the boxes
        (``fn(ctx, action)``; the string ``"none"``: the action moves nothing); without one,
        the boxes of the parts its arguments name are forgotten (their checks are then
        skipped until they are located again), never kept as if nothing had moved them."""
        if self.unc is None or executor is BUILTIN_EXECUTORS.get(a.name):
            return
        effect = getattr(executor, "uncertainty_effect", None)
        if effect == "none":
            return
        if callable(effect):
            effect(self, a)
            return
        for arg in a.args:
            if isinstance(arg, str) and arg in self.belief.parts:
                self.unc.forget(arg)


__all__ = ["UncertaintyContext"]
