# Sourced by paper.sh and test.sh: creates (once) and activates the virtual
# environment that tgq is installed into, with whatever python3 is first on
# PATH. A virtual environment because Debian's own python3 refuses `pip
# install` outside one (PEP 668); Debian's python3-venv and python3-dev are
# installed where that interpreter lacks venv/ensurepip or its C headers.
# TGQ_VENV overrides the location (default .venv in the checkout).
venv=${TGQ_VENV:-.venv}
py=$(command -v python3) || { echo "scripts/venv.sh: no python3 on PATH" >&2; exit 1; }

apt_install() {
  command -v apt-get >/dev/null 2>&1 || return 1
  local sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@"
}

# The C headers the extension compiles against (missing on a stock Debian).
has_headers() {
  "$py" -c 'import os, sys, sysconfig; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))'
}
if ! has_headers; then
  apt_install python3-dev || true
  has_headers ||
    { echo "scripts/venv.sh: $py has no C headers (Python.h); install its development package" >&2; exit 1; }
fi

# A venv whose interpreter no longer runs (moved, or its python removed) is made anew.
if [ -x "$venv/bin/python3" ] && ! "$venv/bin/python3" -c pass 2>/dev/null; then
  rm -rf "$venv"
fi
if [ ! -x "$venv/bin/python3" ]; then
  if ! "$py" -c 'import venv, ensurepip' 2>/dev/null; then
    apt_install python3-venv || true
    "$py" -c 'import venv, ensurepip' 2>/dev/null ||
      { echo "scripts/venv.sh: $py cannot create a virtual environment; install its venv package" >&2; exit 1; }
  fi
  rm -rf "$venv"
  "$py" -m venv "$venv"
fi
# shellcheck disable=SC1091
. "$venv/bin/activate"
python3 -m pip install -q --upgrade pip
