#!/usr/bin/env bash
# Sets up the qiBullet world (libraries/qibullet/graspflow_qibullet.py): a Python 3.9 venv with
# pybullet 3.2.7, qibullet 1.4.6 and numpy, then SoftBank's Pepper meshes in ~/.qibullet/.
#
#   bash libraries/qibullet/setup.sh --accept-softbank-licence
#
# Python 3.9 because qibullet's mesh installer decrypts the meshes with a compiled helper that
# exists only for Python 2.7 and 3.5-3.9. The meshes are SoftBank's, under SoftBank's licence (the
# qibullet package's robot_data/LICENSE), so they are installed only when the user says they accept
# it; qibullet's own installer takes that acceptance as its `agreement` argument.
# Re-running skips what is already done. The venv's place: $GRASPFLOW_QIBULLET_VENV, else
# ~/.cache/graspflow/qibullet-venv.
set -euo pipefail

VENV="${GRASPFLOW_QIBULLET_VENV:-$HOME/.cache/graspflow/qibullet-venv}"
PYTHON_VERSION=3.9.18
PACKAGES=(pybullet==3.2.7 qibullet==1.4.6 numpy)
ACCEPT=0

fail() { echo "graspflow-qibullet setup: $*" >&2; exit 1; }

for arg in "$@"; do
    case "$arg" in
        --accept-softbank-licence|--accept-softbank-license) ACCEPT=1 ;;
        -h|--help) sed -n 2,12p "$0"; exit 0 ;;
        *) fail "unknown argument $arg (the only one is --accept-softbank-licence)" ;;
    esac
done

make_venv() {
    if [ -x "$VENV/bin/python" ] && "$VENV/bin/python" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 9))'; then
        echo "venv: $VENV (already there)"
        return
    fi
    echo "venv: creating $VENV with Python $PYTHON_VERSION"
    mkdir -p "$(dirname "$VENV")"
    PYENV_VERSION=$PYTHON_VERSION python -m venv "$VENV" \
        || fail "cannot create a Python $PYTHON_VERSION venv at $VENV (is Python $PYTHON_VERSION installed under pyenv?)"
}

install_packages() {
    if "$VENV/bin/python" - <<'EOF' 2>/dev/null
import importlib.metadata as m, sys
want = {"pybullet": "3.2.7", "qibullet": "1.4.6"}
sys.exit(any(m.version(p) != v for p, v in want.items()) or not m.version("numpy"))
EOF
    then
        echo "packages: ${PACKAGES[*]} (already installed)"
        return
    fi
    echo "packages: installing ${PACKAGES[*]} (pybullet is a ~100 MB wheel)"
    "$VENV/bin/python" -m pip install --quiet "${PACKAGES[@]}" || fail "pip could not install ${PACKAGES[*]} into $VENV"
}

licence_path() {
    "$VENV/bin/python" -c 'import os, qibullet; print(os.path.join(os.path.dirname(qibullet.__file__), "robot_data", "LICENSE"))' 2>/dev/null | tail -1
}

meshes_installed() {
    # qibullet's own check: the meshes of its version under ~/.qibullet/.
    "$VENV/bin/python" -c 'import sys, qibullet.tools as t; sys.exit(not t._check_resources_installed())' >/dev/null 2>&1
}

install_meshes() {
    local licence
    licence="$(licence_path)" || fail "qibullet does not import from $VENV"
    if meshes_installed; then
        echo "meshes: $("$VENV/bin/python" -c 'import qibullet.tools as t; print(t._get_resources_folder())' 2>/dev/null | tail -1) (already installed)"
        return
    fi
    if [ "$ACCEPT" != 1 ]; then
        echo "graspflow-qibullet setup: Pepper's meshes are not installed." >&2
        echo "  They are SoftBank's and come under SoftBank's licence: $licence" >&2
        echo "  Read it; if you accept it, run again with the flag that says so:" >&2
        echo "    bash libraries/qibullet/setup.sh --accept-softbank-licence" >&2
        exit 2
    fi
    echo "meshes: installing (you accepted SoftBank's licence, $licence)"
    "$VENV/bin/python" -c 'import qibullet.tools as t; t._install_resources(agreement=True)' \
        || fail "qibullet's installer could not install the meshes"
    meshes_installed || fail "the meshes are still missing after qibullet's installer ran"
    # qibullet's installer opens every file to group and others for writing; a URDF anyone may
    # rewrite is not one to load, so take that back.
    chmod -R go-w "$HOME/.qibullet"
}

make_venv
install_packages
install_meshes
echo "done: run the world with $VENV/bin/python libraries/qibullet/graspflow_qibullet.py"
