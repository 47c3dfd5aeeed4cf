#!/usr/bin/env bash
# generate.sh OUTDIR [PYTHON]: the generated C of can/, outside CMake (static
# checks, IDE indexing). Same commands as the build (can/CMakeLists.txt):
#   OUTDIR/dbc/crane_dbc.[ch]            cantools generate_c_source --use-round
#   OUTDIR/dbc402/crane402_dbc.[ch]      the same from crane_cia402.dbc (profile cia402)
#   OUTDIR/cranecan/{catalogue_gen,wire_gen}.h, OUTDIR/{catalogue_gen,codec_gen}.c,
#   OUTDIR/python/crane_dbc_layout.json                         gen_can.py
#   OUTDIR/cranecan/sdo_config_gen.h, OUTDIR/sdo_config_gen.c   gen_eds.py --c-out
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
OUT=${1:?usage: generate.sh OUTDIR [PYTHON]}
PY=${2:-$HERE/../../.venv/bin/python}
mkdir -p "$OUT/dbc"
"$PY" -m cantools generate_c_source "$HERE/../crane.dbc" --database-name crane_dbc --use-round -o "$OUT/dbc" >/dev/null
"$PY" "$HERE/gen_can.py" "$HERE/../crane.dbc" "$OUT"
mkdir -p "$OUT/dbc402"
"$PY" -m cantools generate_c_source "$HERE/../crane_cia402.dbc" --database-name crane402_dbc --use-round -o "$OUT/dbc402" >/dev/null
"$PY" "$HERE/gen_eds.py" --dbc "$HERE/../crane.dbc" --c-out "$OUT"
