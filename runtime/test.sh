#!/usr/bin/env bash
# Build and run every test of the C runtime (doc/runtime.md, "Tests"):
#   1. test vectors from the Python package (runtime/tests/vectors.py), double and float
#   2. native: the C test (test_vectors.c) and the C++ wrapper test (test_wrapper.cpp),
#      double and float, -std=c99 / -std=c++17 -Wall -Wextra -Werror -pedantic
#   3. the same with -fsanitize=address,undefined
#   4. the operation counts stated in skidsteer.h (count_ops.cpp, double and float: the
#      test vectors and a fuzzer on the U.T.A.R. map)
#   5. the build contract: -ffast-math / -ffinite-math-only refused by #error (callers may
#      use them), SS_NODISCARD (a dropped status fails a -Werror build), SKIDSTEER_PREFIX,
#      SKIDSTEER_STATIC, one map copy per program (a C and a C++ file), float odometry
#      drift over an hour, the adaptation against its Python reference (adapt_ref.py)
#   6. the examples: odometry.c on wheel_speeds.csv, controller_sketch.cpp
#   7. 32-bit ARM hard-float (arm-linux-gnueabihf-gcc, run under qemu-arm), double and float
#   8. Cortex-M4F (arm-none-eabi-gcc -Os): compile and link runtime + U.T.A.R. map, sizes;
#      instruction counts per call under qemu-arm (runtime/m4_icount.sh)
# Steps 7 and 8 are skipped (said so) when their toolchain is missing; REQUIRE_CROSS=1 makes
# that a failure. STEPS (default "1 2 3 4 5 6 7 8") runs only the steps it lists (step 1
# always runs: the others read its output); the Python test suite runs STEPS="1 5 6", the
# steps no other test of tests/test_runtime.py makes, and CI runs them all.
# Output goes to $BUILD (default runtime/build). Closing line
# "N passed, N failed", counting the programs and checks run here.
set -uo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
# the runtime's sources: one copy, shipped in the package (skidsteer/runtime_c)
SRC="$ROOT/src/skidsteer/runtime_c"
BUILD="${BUILD:-$HERE/build}"
PYTHON="${PYTHON:-python3}"
CC="${CC:-cc}"
CXX="${CXX:-c++}"
export PYTHONPATH="$ROOT/src${PYTHONPATH:+:$PYTHONPATH}"
mkdir -p "$BUILD"

WARN="-Wall -Wextra -Werror -pedantic"
STRICT="$WARN -Wshadow -Wconversion -Wdouble-promotion -Wcast-qual -Wstrict-prototypes"
passed=0
failed=0
ok() { passed=$((passed + 1)); echo "ok   $*"; }
bad() { failed=$((failed + 1)); echo "FAIL $*"; }
skip() { echo "skip $*"; if [ "${REQUIRE_CROSS:-0}" = 1 ]; then bad "$* (REQUIRE_CROSS=1)"; fi; }
# run NAME CMD...: run a command, its output to $BUILD/NAME.log (shown on failure)
run() {
  local name="$1"; shift
  if "$@" >"$BUILD/$name.log" 2>&1; then ok "$name"; else bad "$name"; tail -25 "$BUILD/$name.log"; fi
}
STEPS="${STEPS:-1 2 3 4 5 6 7 8}"
want() { case " $STEPS " in *" $1 "*) return 0 ;; *) echo "skip step $1 (not in STEPS)"; return 1 ;; esac; }
real_flag() { [ "$1" = float ] && echo "-DSS_REAL_FLOAT"; }

# 1. vectors and the test maps' headers, written by the Python package
for real in double float; do
  run "vectors-$real" "$PYTHON" "$HERE/tests/vectors.py" "$BUILD/vec-$real" "$real"
done
"$PYTHON" - "$BUILD/gen-double" "$BUILD/gen-float" <<'EOF' >"$BUILD/gen.log" 2>&1 && ok "export-c" || bad "export-c"
import sys
from skidsteer.export.c import write_c_runtime
write_c_runtime("utar", sys.argv[1], name="robot", real="double")
write_c_runtime("utar", sys.argv[2], name="robot", real="float")
EOF

# 2, 3. native builds, plain and with sanitizers
SAN="-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all"
for real in double float; do
  V="$BUILD/vec-$real"
  for mode in native sanitize; do
    if [ "$mode" = native ]; then step=2; OPT="-O2"; else step=3; OPT="$SAN"; fi
    want $step >/dev/null || continue
    tag="$mode-$real"
    # shellcheck disable=SC2046,SC2086
    if $CC -std=c99 $STRICT $OPT $(real_flag $real) -c "$SRC/skidsteer.c" -o "$BUILD/ss-$tag.o" \
       && $CC -std=c99 $WARN $OPT $(real_flag $real) -I"$SRC" -I"$V" \
            "$HERE/tests/test_vectors.c" "$BUILD/ss-$tag.o" -lm -o "$BUILD/test_vectors-$tag" \
       && $CXX -std=c++17 $WARN $OPT $(real_flag $real) -I"$SRC" -I"$V" \
            "$HERE/tests/test_wrapper.cpp" "$BUILD/ss-$tag.o" -lm -o "$BUILD/test_wrapper-$tag"
    then
      ok "build-$tag"
      run "c-$tag" "$BUILD/test_vectors-$tag" "$V"
      run "cpp-$tag" "$BUILD/test_wrapper-$tag" "$V"
      grep -h "passed,\|vectors" "$BUILD/c-$tag.log" "$BUILD/cpp-$tag.log" | sed 's/^/       /'
    else
      bad "build-$tag"
    fi
  done
done

# 4. the worst-case operation counts of skidsteer.h
want 4 && for real in double float; do
  cflag=""; [ "$real" = float ] && cflag="-DCOUNT_FLOAT"
  # shellcheck disable=SC2086
  if $CXX -std=c++17 $WARN -O1 $cflag -I"$SRC" -I"$BUILD/vec-$real" "$HERE/tests/count_ops.cpp" \
       -o "$BUILD/count_ops-$real" 2>"$BUILD/count_ops-$real-build.log"; then
    run "count-ops-$real" "$BUILD/count_ops-$real" "$BUILD/vec-$real"
    sed 's/^/       /' "$BUILD/count-ops-$real.log"
  else
    bad "count-ops-$real build"; cat "$BUILD/count_ops-$real-build.log"
  fi
done

# 5. the build contract
if want 5; then
# 5a. the implementation refuses fast-math builds (its NaN/inf checks would vanish)
for flag in -ffast-math -ffinite-math-only; do
  if $CC -std=c99 -O2 $flag -c "$SRC/skidsteer.c" -o "$BUILD/fastmath.o" >"$BUILD/fastmath.log" 2>&1; then
    bad "fast-math: the implementation compiled with $flag"
  elif grep -q "needs IEEE NaN/inf semantics" "$BUILD/fastmath.log"; then
    ok "fast-math: $flag refused by the #error"
  else
    bad "fast-math: $flag failed, but not with the #error"; tail -5 "$BUILD/fastmath.log"
  fi
done
# the control: a caller under -ffast-math that uses its statuses compiles
run "fast-math: a caller may use it" $CC -std=c99 $WARN -O2 -ffast-math -DUSE_IT -I"$SRC" \
  -c "$HERE/tests/ignore_status.c" -o "$BUILD/ignore_ok.o"
# 5b. SS_NODISCARD: a dropped status is an error under -Werror (C and C++)
if $CC -std=c99 $WARN -O2 -I"$SRC" -c "$HERE/tests/ignore_status.c" -o "$BUILD/ignore.o" \
     >"$BUILD/ignore.log" 2>&1; then
  bad "nodiscard: a dropped status compiled in C"
else
  grep -q "unused.result\|nodiscard" "$BUILD/ignore.log" && ok "nodiscard: a dropped status fails (C)" \
    || { bad "nodiscard: C build failed for another reason"; tail -5 "$BUILD/ignore.log"; }
fi
if $CXX -std=c++17 $WARN -O2 -I"$SRC" -x c++ -c "$HERE/tests/ignore_status.c" -o "$BUILD/ignore.o" \
     >"$BUILD/ignore-cpp.log" 2>&1; then
  bad "nodiscard: a dropped status compiled in C++"
else
  grep -q "nodiscard\|unused.result" "$BUILD/ignore-cpp.log" && ok "nodiscard: a dropped status fails (C++)" \
    || { bad "nodiscard: C++ build failed for another reason"; tail -5 "$BUILD/ignore-cpp.log"; }
fi
# 5c. SKIDSTEER_PREFIX renames the linker's symbols; SKIDSTEER_STATIC makes them local
if $CC -std=c99 $STRICT -O2 -DSKIDSTEER_PREFIX=acme_ -c "$SRC/skidsteer.c" -o "$BUILD/prefix.o" \
   && nm "$BUILD/prefix.o" | grep -q " T acme_ss_map_twist$" \
   && ! nm "$BUILD/prefix.o" | grep -q " T ss_map_twist$" \
   && $CC -std=c99 $WARN -O2 -DSKIDSTEER_PREFIX=acme_ -DUSE_IT -I"$SRC" -c "$HERE/tests/ignore_status.c" -o "$BUILD/prefix-caller.o" \
   && nm "$BUILD/prefix-caller.o" | grep -q " U acme_ss_pose_step$"; then
  ok "SKIDSTEER_PREFIX=acme_: the object defines acme_ss_map_twist, callers call acme_ss_pose_step"
else
  bad "SKIDSTEER_PREFIX"
fi
printf '#define SKIDSTEER_STATIC\n#define SKIDSTEER_IMPLEMENTATION\n#include "skidsteer.h"\nint main(void) { ss_twist t; return ss_equivalent_twist(1, 1, 0, 0, &t) == SS_OK ? 0 : 1; }\n' >"$BUILD/static.c"
if $CC -std=c99 $STRICT -O2 -I"$SRC" "$BUILD/static.c" -lm -o "$BUILD/static" && "$BUILD/static" \
   && ! nm "$BUILD/static" | grep -q " T ss_map_twist$"; then
  ok "SKIDSTEER_STATIC: a one-file program, no exported runtime symbol, no unused-function warning"
else
  bad "SKIDSTEER_STATIC"
fi
# 5c'. the inverse's limits can be overridden (#ifndef): with 5 steps of 4 trials a call
# makes at most 2 + 5 x 4 evaluations
printf '#include "skidsteer.h"\n#define UTAR_MAP_STATIC\n#include "utar_map.h"\nint main(void) { ss_real l, r; ss_inverse_info i; ss_status s = ss_map_inverse_ex(&utar_map, (ss_real)0.9, (ss_real)0.4, NULL, &l, &r, &i); return s != SS_OK && i.evaluations <= 22 && SS_INVERSE_MAX_EVALUATIONS == 22 ? 0 : 1; }\n' >"$BUILD/limits.c"
run "SS_INVERSE_MAX_ITER=5, _HALVINGS=4 override" sh -c "$CC -std=c99 $WARN -O2 -DSS_INVERSE_MAX_ITER=5 -DSS_INVERSE_MAX_HALVINGS=4 -I'$SRC' -I'$BUILD/vec-double' '$BUILD/limits.c' '$SRC/skidsteer.c' -lm -o '$BUILD/limits' && '$BUILD/limits'"
# 5d. one copy of a map's tables per program: a C file defines it, a C++ file uses it
G="$BUILD/gen-double"
if $CC -std=c99 $WARN -O2 -I"$G" -c "$HERE/tests/link_a.c" -o "$BUILD/link_a.o" \
   && $CXX -std=c++17 $WARN -O2 -I"$G" "$HERE/tests/link_b.cpp" "$BUILD/link_a.o" -lm -o "$BUILD/link_ab" \
   && [ "$(nm "$BUILD/link_ab" | grep -c " [RrDd] robot_map$")" = 1 ]; then
  run "map header: one copy per program" "$BUILD/link_ab"
else
  bad "map header: one copy per program (build or symbol count)"
fi
# 5e. float odometry over an hour at 1 rad/s in 10 ms steps (and double)
for real in double float; do
  # shellcheck disable=SC2046
  if $CC -std=c99 $WARN -O2 $(real_flag $real) -I"$SRC" "$HERE/tests/drift.c" "$SRC/skidsteer.c" -lm \
       -o "$BUILD/drift-$real"; then
    run "drift-$real" "$BUILD/drift-$real"; sed 's/^/       /' "$BUILD/drift-$real.log"
  else
    bad "drift-$real build"
  fi
done
# 5f. online adaptation: the C runtime against the Python reference of the spec
if "$PYTHON" "$HERE/tests/adapt_ref.py" "$BUILD/adapt" >"$BUILD/adapt-gen.log" 2>&1; then
  for real in double float; do
    # shellcheck disable=SC2046
    if $CC -std=c99 $WARN -O2 $(real_flag $real) -I"$SRC" "$HERE/tests/test_adapt.c" "$SRC/skidsteer.c" -lm \
         -o "$BUILD/test_adapt-$real"; then
      run "adapt-$real" "$BUILD/test_adapt-$real" "$BUILD/adapt"; tail -2 "$BUILD/adapt-$real.log" | sed 's/^/       /'
    else
      bad "adapt-$real build"
    fi
  done
else
  bad "adapt vectors"; tail -5 "$BUILD/adapt-gen.log"
fi
fi  # step 5

# 6. the examples, compiled against the generated folder; the controller sketch against the
#    runtime and the ros2_control stand-in headers only (runtime/tests/ros2_control_standin)
G="$BUILD/gen-double"
if ! want 6; then :
elif $CC -std=c99 $WARN -O2 -I"$G" "$HERE/examples/odometry.c" "$G/skidsteer.c" -lm \
     -o "$BUILD/odometry" && $CC -std=c99 $WARN -O2 -c "$G/skidsteer.c" -o "$BUILD/gen-ss.o" \
   && $CXX -std=c++17 $WARN -O2 -I"$G" -I"$HERE/examples" -I"$HERE/tests/ros2_control_standin" \
     "$HERE/tests/controller_harness.cpp" "$BUILD/gen-ss.o" -lm -o "$BUILD/controller_harness"; then
  ok "build-examples"
  if "$BUILD/odometry" "$HERE/examples/wheel_speeds.csv" >"$BUILD/odometry.csv" 2>"$BUILD/odometry.log"; then
    ok "odometry example"; sed 's/^/       /' "$BUILD/odometry.log"
  else
    bad "odometry example"; cat "$BUILD/odometry.log"
  fi
  run controller-sketch "$BUILD/controller_harness"
  sed 's/^/       /' "$BUILD/controller-sketch.log"
else
  bad "build-examples"
fi

# 7. 32-bit ARM hard-float under qemu
if ! want 7; then :
elif command -v arm-linux-gnueabihf-gcc >/dev/null && command -v arm-linux-gnueabihf-g++ >/dev/null \
   && command -v qemu-arm >/dev/null; then
  for real in double float; do
    V="$BUILD/vec-$real"
    tag="armhf-$real"
    # shellcheck disable=SC2046,SC2086
    if arm-linux-gnueabihf-gcc -std=c99 $STRICT -O2 $(real_flag $real) -c "$SRC/skidsteer.c" -o "$BUILD/ss-$tag.o" \
       && arm-linux-gnueabihf-gcc -std=c99 $WARN -O2 $(real_flag $real) -I"$SRC" -I"$V" \
            "$HERE/tests/test_vectors.c" "$BUILD/ss-$tag.o" -lm -o "$BUILD/test_vectors-$tag" \
       && arm-linux-gnueabihf-g++ -std=c++17 $WARN -O2 $(real_flag $real) -I"$SRC" -I"$V" \
            "$HERE/tests/test_wrapper.cpp" "$BUILD/ss-$tag.o" -lm -o "$BUILD/test_wrapper-$tag"
    then
      ok "build-$tag"
      run "c-$tag" qemu-arm -L /usr/arm-linux-gnueabihf "$BUILD/test_vectors-$tag" "$V"
      run "cpp-$tag" qemu-arm -L /usr/arm-linux-gnueabihf "$BUILD/test_wrapper-$tag" "$V"
      grep -h "passed,\|vectors" "$BUILD/c-$tag.log" "$BUILD/cpp-$tag.log" | sed "s/^/       /"
    else
      bad "build-$tag"
    fi
  done
else
  skip "32-bit ARM: arm-linux-gnueabihf-gcc/g++ or qemu-arm not found (.ci/runtime-deps installs them)"
fi

# 8. Cortex-M4F: compile + link runtime + U.T.A.R. map with a minimal main; sizes
if ! want 8; then :
elif command -v arm-none-eabi-gcc >/dev/null && command -v arm-none-eabi-size >/dev/null; then
  M4="-Os -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -ffunction-sections -fdata-sections"
  : >"$BUILD/m4-size.txt"
  for real in float double; do
    D="$BUILD/m4-$real"
    mkdir -p "$D"
    "$PYTHON" -c "import sys; from skidsteer.export.c import map_header; open(sys.argv[1], 'w').write(map_header('utar', name='utar', real=sys.argv[2]))" "$D/utar_map.h" "$real"
    # shellcheck disable=SC2046,SC2086
    if arm-none-eabi-gcc -std=c99 $STRICT $M4 $(real_flag $real) -fstack-usage -c "$SRC/skidsteer.c" -o "$D/skidsteer.o" \
       && arm-none-eabi-gcc -std=c99 $WARN $M4 $(real_flag $real) -I"$SRC" -I"$D" -c "$HERE/tests/m4_map.c" -o "$D/utar_map.o" \
       && arm-none-eabi-gcc -std=c99 $WARN $M4 $(real_flag $real) -I"$SRC" -I"$D" -c "$HERE/tests/m4_main.c" -o "$D/main.o" \
       && arm-none-eabi-gcc $M4 --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections \
            "$D/main.o" "$D/skidsteer.o" "$D/utar_map.o" -lm -o "$D/firmware.elf"
    then
      ok "cortex-m4f-$real"
      (cd "$D" && arm-none-eabi-size skidsteer.o utar_map.o main.o firmware.elf) | tee -a "$BUILD/m4-size.txt" | sed 's/^/       /'
      echo "       stack frames (bytes, -fstack-usage):" \
        "$(awk -F'\t' '{n=split($1, a, ":"); printf "%s %s, ", a[n], $2}' "$D/skidsteer.su")"
      if [ "$real" = float ]; then
        # a float build must not fall back on software double arithmetic
        if arm-none-eabi-nm "$D/firmware.elf" | grep -q "__aeabi_d"; then
          bad "cortex-m4f-float uses software double routines"
        else
          ok "cortex-m4f-float: no double routines"
        fi
        undef=$(arm-none-eabi-nm -u "$D/skidsteer.o" | awk '{print $2}' | sort | tr '\n' ' ')
        case "$undef" in
          "cosf sinf sqrtf ") ok "cortex-m4f-float: the runtime needs only $undef(sqrtf: adaptation)" ;;
          *) bad "cortex-m4f-float: unexpected external symbols: $undef" ;;
        esac
      fi
    else
      bad "cortex-m4f-$real"
    fi
  done
  # instructions per call of the M4F binary under qemu-arm (doc/runtime.md)
  if command -v qemu-arm >/dev/null; then
    if "$HERE/m4_icount.sh" "$BUILD" >"$BUILD/m4-icount.md" 2>"$BUILD/m4-icount.log"; then
      ok "cortex-m4f instruction counts (runtime/m4_icount.sh)"; sed 's/^/       /' "$BUILD/m4-icount.md"
    else
      bad "cortex-m4f instruction counts"; tail -5 "$BUILD/m4-icount.log"
    fi
  else
    skip "Cortex-M4F instruction counts: qemu-arm not found"
  fi
else
  skip "Cortex-M4F: arm-none-eabi-gcc not found (.ci/runtime-deps installs it)"
fi

echo "runtime/test.sh: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
