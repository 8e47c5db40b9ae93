"""The embedded SWI-Prolog engine: the only module that imports ``janus_swi``.

:func:`get_engine` finds SWI-Prolog (:mod:`iras.logic.swipl`), sets ``SWI_HOME_DIR`` before
janus is imported, consults ``iras/logic/prolog/bridge.pl`` and returns the process-wide
:class:`Engine`. Prolog exceptions come back as :class:`~iras.errors.PrologError` carrying
the error term and, where Prolog names them, file and line; an :class:`~iras.errors.IrasError`
raised by a Python predicate that Prolog called is re-raised as itself.
"""

from __future__ import annotations

import os
import re
import threading
from collections.abc import Iterator
from importlib import resources
from pathlib import Path
from typing import Any

from iras.errors import IrasError, PrologError, RuleFileError, SetupError
from iras.logic import registry
from iras.logic.swipl import SwiInstallation, find_installation

#: The Prolog sources: package data of ``iras`` (``iras/logic/prolog/``), found through
#: :mod:`importlib.resources` so that an installed wheel finds them; ``IRAS_PROLOG_DIR``
#: overrides (tests).
PROLOG_DIR = Path(
    os.environ.get("IRAS_PROLOG_DIR")
    or str(resources.files("iras").joinpath("logic").joinpath("prolog"))
)

_lock = threading.Lock()
_engine: Engine | None = None


class Engine:
    """The one SWI-Prolog engine of this process (janus embeds exactly one).

    Use :func:`get_engine`; do not construct directly.
    """

    def __init__(self, installation: SwiInstallation, janus: Any):
        self.installation = installation
        self._janus = janus
        self._loaded: set[Path] = set()
        bridge = (PROLOG_DIR / "bridge.pl").resolve()
        try:
            janus.consult(str(bridge))
        except janus.PrologError as exc:
            raise self._translate(exc, f"consult({bridge})") from None
        self._loaded.add(bridge)

    # -- loading ------------------------------------------------------------------------
    def consult(self, path: str | Path) -> None:
        """Load a Prolog file once; an error while loading it raises (warnings are printed).

        Raises:
            RuleFileError: the file is missing, has a syntax error, or a directive failed;
                the error names the file and line.
        """
        path = Path(path).resolve()
        if path in self._loaded:
            return
        if not path.is_file():
            raise RuleFileError(path, None, "no such rule file")
        self._load(path, "user", "load_source_file")
        self._loaded.add(path)

    def load_rules(self, path: str | Path, module: str = "user") -> list[tuple[str, str, int, str]]:
        """Load a user's rule file into ``module``, after checking it runs nothing
        (``rule_safety.pl``: declarations only, safe clause bodies; a refused file is not
        loaded at all) and within a time limit; return its warnings.

        Raises:
            RuleFileError: on the first error, naming file and line.
        """
        path = Path(path).resolve()
        if not path.is_file():
            raise RuleFileError(path, None, "no such rule file")
        return self._load(path, module, "load_rule_file")

    def _load(self, path: Path, module: str, how: str) -> list[tuple[str, str, int, str]]:
        problems = self.query_once(f"bridge:{how}(F, M, Ps)", F=str(path), M=module)["Ps"]
        flat = [(str(k), str(f), int(line), str(msg)) for k, f, line, msg in problems]
        errors = [p for p in flat if p[0] == "error"]
        if errors:
            _, file, line, message = errors[0]
            more = f" (and {len(errors) - 1} more error(s))" if len(errors) > 1 else ""
            raise RuleFileError(file or path, line or None, f"{message}{more}")
        return flat

    # -- queries ------------------------------------------------------------------------
    def query_once(self, goal: str, **bindings: Any) -> dict[str, Any]:
        """Run ``goal`` once with the given input bindings; return the bindings.

        The result has ``truth`` (True/False) and one key per free variable.

        Raises:
            PrologError: the goal raised a Prolog exception.
            IrasError: a Python predicate called by the goal raised it.
        """
        try:
            return self._janus.query_once(goal, bindings)
        except self._janus.PrologError as exc:
            raise self._translate(exc, goal) from None

    def query(self, goal: str, **bindings: Any) -> Iterator[dict[str, Any]]:
        """Iterate over all solutions of ``goal`` (see :meth:`query_once`)."""
        try:
            yield from self._janus.query(goal, bindings)
        except self._janus.PrologError as exc:
            raise self._translate(exc, goal) from None

    def holds(self, goal: str, **bindings: Any) -> bool:
        """True when ``goal`` succeeds."""
        return bool(self.query_once(goal, **bindings)["truth"])

    def run_test_file(self, plt: str | Path) -> dict[str, Any]:
        """Run a plunit file; return ``{"passed": n, "failed": [names], "blocked": n}``."""
        return self.query_once("bridge:run_test_file(F, R)", F=str(Path(plt).resolve()))["R"]

    def _translate(self, exc: Any, goal: str) -> IrasError:
        term = str(exc.args[0]) if exc.args else str(exc)
        pending = registry.take_pending_error()
        match = re.match(r"error\(python_error\('?(\w+)'?,", term)
        if pending is not None and match and type(pending).__name__ == match.group(1):
            return pending
        message = getattr(exc, "message", None) or term
        file_line = re.search(r"file\('?([^',]+)'?,\s*(\d+)", term)
        if file_line:
            return PrologError(
                str(message), term=term, file=file_line.group(1), line=int(file_line.group(2))
            )
        return PrologError(f"{message} (in goal: {goal})", term=term)


def _import_janus(inst: SwiInstallation) -> Any:
    os.environ["SWI_HOME_DIR"] = inst.home
    os.environ.setdefault("SWIPL", inst.executable)
    try:
        import janus_swi
    except ImportError as exc:
        raise SetupError(
            f"janus-swi is not importable ({exc}); run `make setup` to build it against "
            f"SWI-Prolog {inst.version_str} at {inst.executable}"
        ) from exc
    return janus_swi


def get_engine() -> Engine:
    """Return the process-wide engine, starting SWI-Prolog on the first call.

    Raises:
        SetupError: SWI-Prolog missing, too old, or janus not usable (with how to fix it).
    """
    global _engine
    with _lock:
        if _engine is None:
            inst = find_installation()
            _engine = Engine(inst, _import_janus(inst))
        return _engine
