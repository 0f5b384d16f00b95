#!/usr/bin/env bash
# Instructions executed per call by the Cortex-M4F build of the runtime (doc/runtime.md,
# "Instructions per call on a Cortex-M4F"): runtime/tests/m4_icount.c, the runtime and the
# U.T.A.R. map compiled with arm-none-eabi-gcc -Os -mcpu=cortex-m4 -mthumb
# -mfpu=fpv4-sp-d16 -mfloat-abi=hard (float and double tables), newlib-nano's sinf/cosf,
# and a 3-instruction _start that exits through a Linux system call, run under qemu-arm in
# user mode one instruction per translation block (-singlestep -d exec,nochain): every
# trace line is one executed instruction. qemu's user mode has no M-profile CPU, so the
# same binary runs on -cpu max, an A-profile core that executes the Thumb-2 and VFPv4
# instructions the M4F build contains: these are instruction counts of the M4F binary, not
# cycles (an M4F takes 1 cycle for most, 14 for VDIV/VSQRT, 2-3 for loads and branches).
# The worst inverse request is the one runtime/tests/count_ops.cpp's fuzzer finds in float.
# Usage: runtime/m4_icount.sh [BUILD_DIR]   (prints a Markdown table; exit 0 if it ran)
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
SRC="$ROOT/src/skidsteer/runtime_c"
BUILD="${1:-$HERE/build}/icount"
PYTHON="${PYTHON:-python3}"
export PYTHONPATH="$ROOT/src${PYTHONPATH:+:$PYTHONPATH}"
for tool in arm-none-eabi-gcc qemu-arm c++; do
  command -v "$tool" >/dev/null || { echo "m4_icount.sh: $tool not found (.ci/runtime-deps)"; exit 3; }
done
mkdir -p "$BUILD"
M4="-Os -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffunction-sections -fdata-sections"
printf '%s\n' 'int main(void);' \
  '__attribute__((naked, noreturn)) void _start(void);' \
  '__attribute__((naked, noreturn)) void _start(void) { __asm__ volatile("bl main\n movs r7, #1\n svc #0\n"); }' \
  >"$BUILD/start.c"
# the fuzzer's worst request in float
"$PYTHON" "$HERE/tests/vectors.py" "$BUILD/vec-float" float >/dev/null
c++ -std=c++17 -O1 -DCOUNT_FLOAT -I"$SRC" -I"$BUILD/vec-float" "$HERE/tests/count_ops.cpp" -o "$BUILD/count_ops"
read -r F Y HAS G0 G1 < <("$BUILD/count_ops" "$BUILD/vec-float" | sed -n 's/^  worst request: //p')
declare -A COUNT
for real in float double; do
  D="$BUILD/$real"
  mkdir -p "$D"
  flag=""; [ "$real" = float ] && flag="-DSS_REAL_FLOAT"
  "$PYTHON" -c "import sys; from skidsteer.export.c import map_header; open(sys.argv[1], 'w').write(map_header('utar', name='utar', real=sys.argv[2]))" "$D/utar_map.h" "$real"
  printf '#define UTAR_MAP_IMPLEMENTATION\n#include "utar_map.h"\n' >"$D/map.c"
  # shellcheck disable=SC2086
  arm-none-eabi-gcc -std=c99 $M4 $flag -nostartfiles -static --specs=nano.specs --specs=nosys.specs \
    -Wl,--gc-sections -I"$SRC" -I"$D" -DWORST_F="$F" -DWORST_Y="$Y" -DWORST_G0="$G0" -DWORST_G1="$G1" \
    "$BUILD/start.c" "$HERE/tests/m4_icount.c" "$D/map.c" "$SRC/skidsteer.c" -lm -o "$D/icount.elf"
  mark=$(arm-none-eabi-nm "$D/icount.elf" | awk '$3 == "mark" {print $1}')
  qemu-arm -cpu max -singlestep -d exec,nochain -D "$D/trace.log" "$D/icount.elf"
  # instructions between consecutive entries of mark(); the first pair is the empty one
  counts=$(awk -v m="$mark" '
    { split($4, f, "/"); pc = f[2] }
    pc == m { if (n > 0) print k; n++; k = 0; next }
    n > 0 { k++ }' "$D/trace.log")
  rm -f "$D/trace.log"
  i=0
  for c in $counts; do COUNT[$real,$i]=$c; i=$((i + 1)); done
  [ "$i" = 10 ] || { echo "m4_icount.sh: expected 10 marks, got $i ($real)"; exit 1; }
done
row() {  # label, index
  local f=$((COUNT[float,$2] - COUNT[float,0])) d=$((COUNT[double,$2] - COUNT[double,0]))
  [ "$2" = 6 ] && d="not run (software double)"
  printf '| %s | %s | %s |\n' "$1" "$f" "$d"
}
echo "| call (U.T.A.R. map) | instructions, float build | instructions, double build (software double) |"
echo "|---|---|---|"
row '`ss_map_twist` in the grid' 1
row '`ss_pose_step`, angle 0.004 rad (series; `sinf`, `cosf` of the yaw)' 2
row '`ss_pose_step`, angle 0.03 rad (`sinf`, `cosf` of the yaw and the angle)' 3
row '`ss_map_inverse`, a reachable request, default start' 4
row '`ss_map_inverse_opt`, warm start 0.02 m/s off' 5
row "\`ss_map_inverse_opt\`, the fuzzer's worst request (float: V_F $(printf '%.4f' "$F"), yaw rate $(printf '%.4f' "$Y"), warm start)" 6
row '`ss_map_inverse_opt`, the same with a budget of 12 evaluations' 7
row '`ss_adapt_update` (yaw-rate and gain updates)' 8
row '`ss_equivalent_twist`' 9
echo
echo "(arm-none-eabi-gcc $(arm-none-eabi-gcc -dumpfullversion) -Os, newlib-nano; $(qemu-arm --version | head -1), -cpu max -singlestep; the calls of mark() subtracted: each figure includes the call's argument set-up, a few instructions)"
