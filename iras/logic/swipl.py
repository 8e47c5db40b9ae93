"""Finding the SWI-Prolog installation that iras runs on, before janus is imported.

janus-swi is linked against one ``libswipl``; starting it with another installation's boot
file aborts the whole process ("incompatible VM-signature"). So iras picks the installation
explicitly and sets ``SWI_HOME_DIR`` before ``import janus_swi``. The order:

1. ``$SWIPL`` if set (an executable name or path): must be >= :data:`MIN_VERSION` and, when
   setup recorded which installation janus was built against, that same one.
2. The record ``<venv>/iras-swipl.env`` written by ``scripts/setup.sh``.
3. ``swipl`` on ``PATH``.
4. ``~/.cache/iras/swipl-*`` built by setup.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

from iras.errors import JanusMismatch, SetupError, SwiPrologNotFound, SwiPrologTooOld

#: Oldest SWI-Prolog that janus-swi accepts.
MIN_VERSION = (9, 1, 12)
#: Seconds allowed for ``swipl --dump-runtime-variables``.
PROBE_TIMEOUT_S = 20.0


@dataclass(frozen=True)
class SwiInstallation:
    """One SWI-Prolog installation.

    Attributes:
        executable: path of ``swipl``.
        version: (major, minor, patch).
        home: its ``PLBASE`` (the value for ``SWI_HOME_DIR``).
        source: how it was chosen: ``SWIPL``, ``setup record``, ``PATH`` or ``cache``.
    """

    executable: str
    version: tuple[int, int, int]
    home: str
    source: str

    @property
    def version_str(self) -> str:
        """The version as ``"9.2.9"``."""
        return ".".join(map(str, self.version))


def _decode_version(num: int) -> tuple[int, int, int]:
    return (num // 10000, num // 100 % 100, num % 100)


def probe(executable: str, source: str) -> SwiInstallation:
    """Run ``swipl --dump-runtime-variables`` and return what it reports.

    Raises:
        SetupError: the program does not run or does not answer as SWI-Prolog does.
    """
    try:
        out = subprocess.run(
            [executable, "--dump-runtime-variables=sh"],
            capture_output=True,
            text=True,
            timeout=PROBE_TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise SetupError(
            f"cannot run SWI-Prolog at {executable} (chosen by {source}): {exc}"
        ) from exc
    values: dict[str, str] = {}
    for line in out.stdout.splitlines():
        key, sep, value = line.partition("=")
        if sep:
            values[key.strip()] = value.strip().rstrip(";").strip('"')
    try:
        version = _decode_version(int(values["PLVERSION"]))
        home = values["PLBASE"]
    except (KeyError, ValueError) as exc:
        raise SetupError(
            f"{executable} (chosen by {source}) did not report PLVERSION/PLBASE; is it SWI-Prolog? "
            f"exit {out.returncode}, stderr: {out.stderr.strip()[:200]}"
        ) from exc
    return SwiInstallation(executable, version, home, source)


def record_path() -> Path:
    """Where setup records the SWI-Prolog that janus was built against."""
    return Path(sys.prefix) / "iras-swipl.env"


def read_record() -> SwiInstallation | None:
    """Return the installation recorded by setup, or None when there is no usable record."""
    path = record_path()
    if not path.is_file():
        return None
    values = dict(line.split("=", 1) for line in path.read_text().splitlines() if "=" in line)
    try:
        exe, home = values["IRAS_SWIPL"], values["IRAS_SWIPL_HOME"]
        version = _decode_version(int(values["IRAS_SWIPL_VERSION"]))
    except (KeyError, ValueError):
        return None
    if not (Path(exe).is_file() and Path(home).is_dir()):
        return None
    return SwiInstallation(exe, version, home, "setup record")


def _check(inst: SwiInstallation) -> SwiInstallation:
    if inst.version < MIN_VERSION:
        raise SwiPrologTooOld(
            inst.executable, inst.version_str, ".".join(map(str, MIN_VERSION)), inst.source
        )
    return inst


def find_installation() -> SwiInstallation:
    """Choose the SWI-Prolog installation, in the order of this module's docstring.

    Raises:
        SwiPrologTooOld: the chosen installation is older than :data:`MIN_VERSION`.
        JanusMismatch: ``$SWIPL`` names another installation than janus was built against.
        SwiPrologNotFound: nothing was found.
    """
    searched: list[str] = []
    record = read_record()
    env = os.environ.get("SWIPL")
    if env:
        exe = shutil.which(env)
        if exe is None:
            raise SetupError(f"SWIPL={env} is not an executable")
        inst = _check(probe(exe, "SWIPL"))
        if record is not None and Path(inst.home).resolve() != Path(record.home).resolve():
            raise JanusMismatch(inst.executable, record.executable)
        return inst
    searched.append("$SWIPL (unset)")
    if record is not None:
        return _check(record)
    searched.append(str(record_path()))
    on_path = shutil.which("swipl")
    if on_path:
        return _check(probe(on_path, "PATH"))
    searched.append("swipl on PATH")
    cache = Path(os.environ.get("IRAS_CACHE_DIR", Path.home() / ".cache" / "iras"))
    for exe in sorted(cache.glob("swipl-*/bin/swipl"), reverse=True):
        return _check(probe(str(exe), "cache"))
    searched.append(str(cache / "swipl-*"))
    raise SwiPrologNotFound(searched)
