"""The iras exception hierarchy: one root, :class:`IrasError`, and subclasses that carry
the values that explain them.

Every error a user can cause (bad input, missing SWI-Prolog, unreachable pose, malformed
rule file) is raised as an :class:`IrasError`; the CLI turns it into a one-line message
and a non-zero exit code, never a traceback.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


class IrasError(Exception):
    """Root of every error that iras raises on purpose.

    Attributes:
        exit_code: the process exit code the CLI uses for this error (2: bad input or
            environment, 1: a run that failed).
    """

    exit_code: int = 2


class SetupError(IrasError):
    """The environment is not usable (SWI-Prolog missing or too old, janus not built)."""


class SwiPrologNotFound(SetupError):
    """No ``swipl`` executable was found where iras looked.

    Args:
        searched: the places looked at, in order.
    """

    def __init__(self, searched: list[str]):
        self.searched = list(searched)
        super().__init__(
            "SWI-Prolog (swipl) not found; looked at: "
            + ", ".join(self.searched)
            + ". Run `make setup` (builds SWI-Prolog >= 9.1.12 into ~/.cache/iras) "
            "or set SWIPL=/path/to/swipl."
        )


class SwiPrologTooOld(SetupError):
    """The ``swipl`` found is older than janus-swi supports.

    Args:
        path: the swipl executable.
        found: version found, e.g. ``"9.0.4"``.
        required: minimum version, e.g. ``"9.1.12"``.
        source: how it was chosen (``"SWIPL"``, ``"PATH"``, ``"setup record"``).
    """

    def __init__(self, path: str, found: str, required: str, source: str):
        self.path, self.found, self.required, self.source = path, found, required, source
        super().__init__(
            f"SWI-Prolog {found} at {path} (chosen by {source}) is too old: janus-swi "
            f"needs >= {required}. Unset SWIPL or point it at a newer swipl, or run "
            "`make setup`, which builds a suitable one into ~/.cache/iras."
        )


class JanusMismatch(SetupError):
    """janus-swi was built against another SWI-Prolog than the one selected.

    Loading it would abort the process with an incompatible VM signature, so iras refuses.
    """

    def __init__(self, selected: str, built_against: str):
        self.selected, self.built_against = selected, built_against
        super().__init__(
            f"janus-swi in this environment was built against the SWI-Prolog at "
            f"{built_against}, but {selected} is selected. Rebuild with "
            f"`SWIPL={selected} make setup`, or unset SWIPL."
        )


class PrologError(IrasError):
    """A Prolog goal raised an exception.

    Attributes:
        term: the Prolog error term, as text (``error(type_error(atom, 3), context(...))``).
        file: source file the error refers to, when Prolog names one.
        line: line in that file, when known.
    """

    def __init__(
        self, message: str, term: str = "", file: str | None = None, line: int | None = None
    ):
        self.term, self.file, self.line = term, file, line
        where = f"{file}:{line}: " if file and line else (f"{file}: " if file else "")
        super().__init__(f"{where}{message}")


class RuleFileError(PrologError):
    """A Prolog rule file (the project's or a user's) could not be loaded.

    Args:
        path: the rule file.
        line: the line of the problem, when known.
        message: what is wrong.
    """

    def __init__(self, path: str | Path, line: int | None, message: str, term: str = ""):
        self.path = str(path)
        super().__init__(message, term=term, file=self.path, line=line)


class UnknownPart(IrasError):
    """A part name that is not in the model database."""

    def __init__(self, name: str, known: list[str]):
        self.name, self.known = name, sorted(known)
        super().__init__(f"unknown part {name!r}; known parts: {', '.join(self.known)}")


class InvalidValue(IrasError):
    """A numeric input that is NaN, infinite or outside its domain.

    Args:
        what: which input (e.g. ``"pose of peg"``).
        value: the offending value.
        why: the rule it breaks.
    """

    def __init__(self, what: str, value: Any, why: str):
        self.what, self.value, self.why = what, value, why
        super().__init__(f"invalid {what}: {value!r} ({why})")


class SensingFailure(IrasError):
    """A sensor could not locate a part, and says why rather than guess (Sec. IX).

    Args:
        part: the part that was asked for.
        reason: a short machine-readable reason: ``"overlap"``, ``"out_of_view"``,
            ``"no_match"``, ``"not_found"``, ``"unreachable_view"``.
        detail: a sentence for people, with the values that explain it.
    """

    exit_code = 1

    def __init__(self, part: str, reason: str, detail: str = ""):
        self.part, self.reason, self.detail = part, reason, detail
        text = f"could not locate {part!r}: {reason}"
        super().__init__(f"{text} ({detail})" if detail else text)
