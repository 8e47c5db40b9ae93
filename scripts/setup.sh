#!/usr/bin/env bash
# Provision everything iras needs, idempotently: a SWI-Prolog >= 9.1.12, then .venv with iras
# (editable, with its dev extra: pytest, ruff, import-linter, mypy) and janus-swi built against that
# SWI-Prolog. Run by `make setup`, and so by `make demo`, `make test`, `make lint` and
# `make bench`. When everything is in place it only checks and takes well under 10 s.
#
# Choice of SWI-Prolog, in order:
#   1. $SWIPL, if set (it must be >= 9.1.12, else this stops);
#   2. the swipl recorded by an earlier run in .venv/iras-swipl.env, if still there and recent;
#   3. `swipl` on PATH, if recent enough;
#   4. the per-user cache prefix ~/.cache/iras/swipl-<version> built by an earlier run;
#   5. Debian's swi-prolog-nox, when apt's candidate is recent enough;
#   6. a build of the upstream tarball that Debian publishes as the source package of its next
#      release (fetched by apt, which verifies its checksum) into ~/.cache/iras/swipl-<version>.
# Logs of long steps go to ~/.cache/iras/logs/.
set -euo pipefail

MIN_VERSION="9.1.12"
SOURCE_SUITE="${IRAS_SWIPL_SOURCE_SUITE:-trixie}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
CACHE="${IRAS_CACHE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/iras}"
LOGS="$CACHE/logs"
RECORD="$VENV/iras-swipl.env"
STAMP="$VENV/.iras-setup-stamp"
PYTHON="${PYTHON:-python3}"

step() { printf '[setup] %s\n' "$*" >&2; }
fail() { printf '[setup] ERROR: %s\n' "$*" >&2; exit 1; }

# version_num 9.2.9 -> 90209 (SWI-Prolog's PLVERSION encoding)
version_num() { local IFS=.; set -- $1; echo $(( ${1:-0} * 10000 + ${2:-0} * 100 + ${3:-0} )); }
MIN_NUM=$(version_num "$MIN_VERSION")

# swipl_info PATH -> prints "PLVERSION PLBASE" or nothing when PATH is not a working swipl
swipl_info() {
  local exe=$1 out
  [ -x "$exe" ] || return 1
  out=$(timeout 20 "$exe" --dump-runtime-variables=sh 2>/dev/null) || return 1
  local ver base
  ver=$(printf '%s\n' "$out" | sed -n 's/^PLVERSION="\{0,1\}\([0-9]*\)"\{0,1\};\{0,1\}$/\1/p' | head -n1)
  base=$(printf '%s\n' "$out" | sed -n 's/^PLBASE="\{0,1\}\([^"]*\)"\{0,1\};\{0,1\}$/\1/p' | head -n1)
  [ -n "$ver" ] && [ -n "$base" ] || return 1
  printf '%s %s\n' "$ver" "$base"
}

pretty() { local n=$1; echo "$(( n / 10000 )).$(( n / 100 % 100 )).$(( n % 100 ))"; }

# accept PATH SOURCE -> sets SWIPL_EXE/SWIPL_VER/SWIPL_HOME when PATH is recent enough
accept() {
  local exe=$1 src=$2 info
  info=$(swipl_info "$exe") || return 1
  local ver=${info%% *} base=${info#* }
  if [ "$ver" -lt "$MIN_NUM" ]; then
    step "skipping $src swipl $(pretty "$ver") at $exe (need >= $MIN_VERSION)"
    return 1
  fi
  SWIPL_EXE=$exe; SWIPL_VER=$ver; SWIPL_HOME=$base; SWIPL_SRC=$src
  return 0
}

find_swipl() {
  if [ -n "${SWIPL:-}" ]; then
    local exe
    exe=$(command -v "$SWIPL" 2>/dev/null || true)
    [ -n "$exe" ] || fail "SWIPL=$SWIPL is not an executable"
    local info
    info=$(swipl_info "$exe") || fail "SWIPL=$SWIPL does not run as SWI-Prolog (swipl --dump-runtime-variables failed)"
    local ver=${info%% *}
    [ "$ver" -ge "$MIN_NUM" ] || fail "SWIPL=$SWIPL is SWI-Prolog $(pretty "$ver"); janus-swi needs >= $MIN_VERSION. Unset SWIPL to let setup build one."
    accept "$exe" "SWIPL" && return 0
  fi
  if [ -f "$RECORD" ]; then
    local rec
    rec=$(sed -n 's/^IRAS_SWIPL=//p' "$RECORD" | head -n1)
    [ -n "$rec" ] && accept "$rec" "earlier setup" && return 0
  fi
  local onpath
  onpath=$(command -v swipl 2>/dev/null || true)
  [ -n "$onpath" ] && accept "$onpath" "PATH" && return 0
  local cached
  for cached in $(ls -d "$CACHE"/swipl-*/bin/swipl 2>/dev/null | sort -rV); do
    accept "$cached" "cache" && return 0
  done
  return 1
}

need_root() {
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || fail "installing Debian packages needs root (or sudo): $*"
    echo sudo
  fi
}

apt_install() {
  # apt_install PKG... : installs the packages not yet installed
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo; sudo=$(need_root "${missing[*]}")
  step "installing Debian packages: ${missing[*]} (log: $LOGS/apt-install.log)"
  if ! $sudo apt-get update >"$LOGS/apt-update.log" 2>&1; then
    fail "apt-get update failed (no network to the package registry?); see $LOGS/apt-update.log"
  fi
  if ! DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}" \
      >"$LOGS/apt-install.log" 2>&1; then
    fail "apt-get install ${missing[*]} failed; see $LOGS/apt-install.log"
  fi
}

try_debian_package() {
  command -v apt-cache >/dev/null 2>&1 || return 1
  local cand
  cand=$(apt-cache policy swi-prolog-nox 2>/dev/null | sed -n 's/^ *Candidate: *//p' | head -n1)
  [ -n "$cand" ] && [ "$cand" != "(none)" ] || return 1
  local upstream=${cand#*:}; upstream=${upstream%%[-+~]*}
  [ "$(version_num "$upstream")" -ge "$MIN_NUM" ] || {
    step "Debian's swi-prolog-nox candidate is $cand (< $MIN_VERSION): building from source instead"
    return 1
  }
  apt_install swi-prolog-nox
  accept /usr/bin/swipl "Debian package"
}

# The deb-src URI of the system's main Debian archive, read from its own apt sources.
debian_archive_uri() {
  local f uri
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    uri=$(awk 'BEGIN{RS=""} /Suites:[^\n]*(bookworm|trixie|stable)( |\n|$)/ && !/security/ {
             if (match($0, /URIs:[ \t]*[^ \t\n]+/)) { s=substr($0, RSTART, RLENGTH); sub(/URIs:[ \t]*/, "", s); print s; exit } }' "$f")
    [ -n "$uri" ] && { echo "$uri"; return 0; }
  done
  if [ -f /etc/apt/sources.list ]; then
    uri=$(awk '$1=="deb" && $0 !~ /security/ { for (i=2;i<=NF;i++) if ($i ~ /^[a-z]+:\/\//) { print $i; exit } }' /etc/apt/sources.list)
    [ -n "$uri" ] && { echo "$uri"; return 0; }
  fi
  return 1
}

build_from_source() {
  command -v apt-get >/dev/null 2>&1 || fail "no swipl >= $MIN_VERSION found and no apt-get to fetch one; install SWI-Prolog >= $MIN_VERSION and set SWIPL"
  apt_install cmake ninja-build gcc g++ make libgmp-dev zlib1g-dev libreadline-dev libssl-dev dpkg-dev
  local uri; uri=$(debian_archive_uri) || fail "could not read the Debian archive URI from /etc/apt/sources.list.d/*.sources"
  local work="$CACHE/src"
  local aptdir="$work/apt"
  mkdir -p "$aptdir/lists/partial" "$aptdir/archives/partial" "$aptdir/sources.list.d"
  printf 'deb-src %s %s main\n' "$uri" "$SOURCE_SUITE" >"$aptdir/sources.list"
  local aptopts=(-o "Dir::Etc::SourceList=$aptdir/sources.list" -o "Dir::Etc::SourceParts=$aptdir/sources.list.d"
                 -o "Dir::State::Lists=$aptdir/lists" -o "Dir::Cache::Archives=$aptdir/archives"
                 -o "APT::Get::List-Cleanup=0")
  local tarball
  tarball=$(ls "$work"/swi-prolog_*.orig.tar.* 2>/dev/null | sort -V | tail -n1 || true)
  if [ -z "$tarball" ]; then
    step "fetching the SWI-Prolog source tarball of Debian '$SOURCE_SUITE' through apt (log: $LOGS/apt-source.log)"
    apt-get "${aptopts[@]}" update >"$LOGS/apt-source.log" 2>&1 \
      || fail "apt-get update for the '$SOURCE_SUITE' source index failed; see $LOGS/apt-source.log"
    (cd "$work" && apt-get "${aptopts[@]}" source --tar-only --download-only swi-prolog) >>"$LOGS/apt-source.log" 2>&1 \
      || fail "apt-get source swi-prolog failed; see $LOGS/apt-source.log"
    tarball=$(ls "$work"/swi-prolog_*.orig.tar.* 2>/dev/null | sort -V | tail -n1 || true)
    [ -n "$tarball" ] || fail "apt-get source left no swi-prolog tarball in $work; see $LOGS/apt-source.log"
  fi
  local version; version=$(basename "$tarball" | sed -E 's/^swi-prolog_([0-9.]+).*/\1/')
  [ "$(version_num "$version")" -ge "$MIN_NUM" ] || fail "the '$SOURCE_SUITE' source package is SWI-Prolog $version, older than $MIN_VERSION"
  local prefix="$CACHE/swipl-$version"
  local srcdir="$work/swipl-$version"
  step "building SWI-Prolog $version into $prefix (about 2 minutes on 2 cores; log: $LOGS/swipl-build.log)"
  rm -rf "$srcdir" && mkdir -p "$srcdir"
  tar -xf "$tarball" -C "$srcdir" --strip-components=1 || fail "could not unpack $tarball"
  local py; py=$(command -v "$PYTHON") || fail "no $PYTHON for the janus (swipy) package"
  {
    cmake -S "$srcdir" -B "$srcdir/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_INSTALL_PREFIX="$prefix" -DSWIPL_PACKAGES_X=OFF -DSWIPL_PACKAGES_JAVA=OFF \
      -DSWIPL_PACKAGES_ODBC=OFF -DSWIPL_PACKAGES_BDB=OFF -DINSTALL_DOCUMENTATION=OFF \
      -DBUILD_TESTING=OFF -DPython_EXECUTABLE="$py" &&
    ninja -C "$srcdir/build" &&
    ninja -C "$srcdir/build" install
  } >"$LOGS/swipl-build.log" 2>&1 || { rm -rf "$prefix"; fail "building SWI-Prolog failed; see $LOGS/swipl-build.log"; }
  rm -rf "$srcdir"
  accept "$prefix/bin/swipl" "built from source" || fail "the freshly built $prefix/bin/swipl does not run; see $LOGS/swipl-build.log"
  "$prefix/bin/swipl" -g "use_module(library(janus)),halt" -t "halt(1)" >/dev/null 2>&1 \
    || fail "the built SWI-Prolog lacks library(janus) (Python headers missing?); see $LOGS/swipl-build.log"
}

main() {
  mkdir -p "$LOGS"
  SWIPL_EXE=""
  if find_swipl; then
    :
  elif try_debian_package; then
    :
  else
    build_from_source
  fi
  step "SWI-Prolog $(pretty "$SWIPL_VER") at $SWIPL_EXE ($SWIPL_SRC)"

  if [ ! -x "$VENV/bin/python" ]; then
    step "creating $VENV with $($PYTHON --version 2>&1)"
    "$PYTHON" -m venv "$VENV" || fail "python -m venv failed (install python3-venv?)"
  fi

  local want
  want="$(cat "$ROOT/pyproject.toml" | sha256sum | cut -c1-16) $SWIPL_EXE $SWIPL_VER"
  # Up to date: same pyproject.toml and SWI-Prolog as the last install, iras and janus-swi
  # importable, and the dev extra's tools (pytest, ruff, lint-imports, mypy) in place.
  if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want" ] \
      && [ -x "$VENV/bin/pytest" ] && [ -x "$VENV/bin/ruff" ] && [ -x "$VENV/bin/lint-imports" ] \
      && [ -x "$VENV/bin/mypy" ] && "$VENV/bin/python" -c "import xdist" >/dev/null 2>&1 \
      && "$VENV/bin/python" -c "import iras, janus_swi" >/dev/null 2>&1; then
    step "Python environment up to date ($VENV)"
  else
    local built_for=""
    [ -f "$RECORD" ] && built_for=$(sed -n 's/^IRAS_SWIPL=//p' "$RECORD" | head -n1)
    step "installing iras and its dependencies into $VENV (log: $LOGS/pip.log)"
    "$VENV/bin/python" -m pip install --quiet --upgrade pip >"$LOGS/pip.log" 2>&1 \
      || fail "pip upgrade failed (no network to PyPI?); see $LOGS/pip.log"
    if [ "$built_for" != "$SWIPL_EXE" ]; then
      # janus-swi is a source package linked against one SWI-Prolog: never reuse a wheel built
      # for another one.
      SWIPL="$SWIPL_EXE" PATH="$(dirname "$SWIPL_EXE"):$PATH" "$VENV/bin/python" -m pip install \
        --no-cache-dir --no-binary janus-swi --force-reinstall --no-deps "janus-swi>=1.5.0" >>"$LOGS/pip.log" 2>&1 \
        || fail "building janus-swi against $SWIPL_EXE failed; see $LOGS/pip.log"
    fi
    SWIPL="$SWIPL_EXE" PATH="$(dirname "$SWIPL_EXE"):$PATH" "$VENV/bin/python" -m pip install \
      --no-binary janus-swi -e "$ROOT[dev]" >>"$LOGS/pip.log" 2>&1 \
      || fail "pip install -e .[dev] failed; see $LOGS/pip.log"
    printf 'IRAS_SWIPL=%s\nIRAS_SWIPL_HOME=%s\nIRAS_SWIPL_VERSION=%s\n' "$SWIPL_EXE" "$SWIPL_HOME" "$SWIPL_VER" >"$RECORD"
    echo "$want" >"$STAMP"
  fi
  [ -f "$RECORD" ] || printf 'IRAS_SWIPL=%s\nIRAS_SWIPL_HOME=%s\nIRAS_SWIPL_VERSION=%s\n' "$SWIPL_EXE" "$SWIPL_HOME" "$SWIPL_VER" >"$RECORD"
  step "ready: $VENV/bin/iras"
}

main "$@"
