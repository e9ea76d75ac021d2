#!/usr/bin/env bash
# Builds ROSCO's controller (libdiscon.so) with its ZeroMQ client from the `rosco` wheel's own
# sources, for the test that drives it against `wakesteer serve` (crates/wakesteer-cli/tests/rosco_discon.rs).
#
#   scripts/setup-rosco.sh [OUT_DIR]      # default: ${CARGO_TARGET_DIR:-target}/rosco
#
# Idempotent and cached: when OUT_DIR/lib/libdiscon.so was built from the pinned version and
# exports the ZeroMQ client, it only prints the library's path. Otherwise it installs what is
# missing (Debian: gfortran, cmake, pkg-config, libzmq3-dev — `apt-get update` once, only when
# something is missing), downloads the wheel with pip (no dependencies), unpacks it and builds
# rosco/controller with cmake. The last line printed is the library's path.
set -euo pipefail

ROSCO_VERSION="${ROSCO_VERSION:-2.10.6}"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
OUT="${1:-$TARGET/rosco}"
LIB="$OUT/lib/libdiscon.so"
STAMP="$OUT/lib/VERSION"

has_zmq_client() { nm -D "$1" 2>/dev/null | grep -q ' T zmq_client$'; }

if [[ -f "$LIB" && -f "$STAMP" && -f "$OUT/NREL-5MW/DISCON.IN" && "$(cat "$STAMP")" == "$ROSCO_VERSION" ]] && has_zmq_client "$LIB"; then
    echo "$LIB"
    exit 0
fi

# Only what is missing is installed (the test may run where the tools are already there).
missing=()
command -v gfortran >/dev/null || missing+=(gfortran)
command -v cmake >/dev/null || missing+=(cmake)
command -v pkg-config >/dev/null || missing+=(pkg-config)
if ! command -v pkg-config >/dev/null || ! pkg-config --exists libzmq; then
    missing+=(libzmq3-dev)
fi
command -v nm >/dev/null || missing+=(binutils)
if ((${#missing[@]})); then
    echo "setup-rosco: installing ${missing[*]}" >&2
    if [[ $(id -u) -ne 0 ]] || ! command -v apt-get >/dev/null; then
        echo "setup-rosco: need ${missing[*]} (Debian: apt-get install ${missing[*]}) and cannot install them here" >&2
        exit 1
    fi
    apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

WORK="$OUT/work"
rm -rf "$WORK"
mkdir -p "$WORK/wheel" "$OUT/lib"
PYTHON="$(command -v python3 || command -v python)"
"$PYTHON" -m pip download --quiet --no-deps --dest "$WORK" "rosco==$ROSCO_VERSION" >&2
wheel=("$WORK"/rosco-"$ROSCO_VERSION"-*.whl)
# Only the controller's sources are needed; the wheel's prebuilt library is not used.
"$PYTHON" - "${wheel[0]}" "$WORK/wheel" <<'PY'
import sys, zipfile
with zipfile.ZipFile(sys.argv[1]) as z:
    case = "Examples/Test_Cases/NREL-5MW/"
    keep = [n for n in z.namelist() if n.startswith("rosco/controller/")
            or n in (case + "DISCON.IN", case + "Cp_Ct_Cq.NREL5MW.txt")]
    z.extractall(sys.argv[2], keep)
PY
SRC="$WORK/wheel/rosco/controller"
cmake -S "$SRC" -B "$WORK/build" -DCMAKE_BUILD_TYPE=Release >&2
cmake --build "$WORK/build" --parallel 2 >&2
cp "$WORK/build/libdiscon.so" "$LIB.tmp"
if ! has_zmq_client "$LIB.tmp"; then
    echo "setup-rosco: the built libdiscon.so has no zmq_client (libzmq not found by pkg-config?)" >&2
    exit 1
fi
mv "$LIB.tmp" "$LIB"
echo "$ROSCO_VERSION" > "$STAMP"
# Keep the interface registry and ROSCO's NREL 5 MW example controller input (DISCON.IN and its
# rotor performance table) beside the library: the test starts from that DISCON.IN.
cp "$SRC/rosco_registry/wfc_interface.yaml" "$OUT/lib/"
mkdir -p "$OUT/NREL-5MW"
cp "$WORK/wheel/Examples/Test_Cases/NREL-5MW/DISCON.IN" "$WORK/wheel/Examples/Test_Cases/NREL-5MW/Cp_Ct_Cq.NREL5MW.txt" "$OUT/NREL-5MW/"
rm -rf "$WORK"
echo "$LIB"
