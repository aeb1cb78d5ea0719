#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Portability proof for the firmware core (issue 2).
#   check_arm_build.sh arm  <core-dir> <out-dir>   cross-builds firmware/core for a Cortex-M4F
#                                                  (newlib) into a static library and checks it
#   check_arm_build.sh host <static-library>       checks the host build of the core the same way
# The check fails if an object references the heap (malloc/free/new/delete), exceptions
# (__cxa_throw, __cxa_allocate_exception, personality, unwinder), RTTI, iostreams or stdio,
# thread-safe statics, or defines writable data (.data/.bss: the core has no globals).
set -euo pipefail

forbidden_re='^(malloc|free|calloc|realloc|_malloc_r|_free_r|_calloc_r|_realloc_r|aligned_alloc|posix_memalign|_Zn[wa][mj].*|_Zd[la]Pv.*|__cxa_throw|__cxa_allocate_exception|__cxa_begin_catch|__cxa_end_catch|__cxa_rethrow|__gxx_personality_v0|_Unwind_.*|__cxa_guard_acquire|__cxa_guard_release|__dynamic_cast|_ZTI.*|_ZTS.*|_ZNSt8ios_base.*|_ZSt4cout|_ZSt4cerr|_ZNSo.*|_ZNSi.*|_ZSt.*basic_ostream.*|printf|fprintf|puts|fopen|fwrite|exit|abort)$'

check_symbols() {
  local nm_tool="$1" lib="$2" status=0
  # every symbol an object needs from outside
  local bad
  bad=$("$nm_tool" -u "$lib" | awk 'NF>=2 && $1=="U"{print $2}' | sort -u | grep -E "$forbidden_re" || true)
  if [[ -n "$bad" ]]; then
    echo "FAIL: $lib references forbidden symbols:" >&2
    echo "$bad" | sed 's/^/  /' >&2
    status=1
  fi
  # writable data = globals or function statics (allowed: none)
  local data
  data=$("$nm_tool" "$lib" | awk 'NF>=3 && $2 ~ /^[BbDdGgSs]$/ {print $3}' | sort -u || true)
  if [[ -n "$data" ]]; then
    echo "FAIL: $lib defines writable data (globals/statics):" >&2
    echo "$data" | sed 's/^/  /' >&2
    status=1
  fi
  # what the library needs from outside itself (its own cross-object references removed)
  local external
  external=$(comm -23 <("$nm_tool" -u "$lib" | awk 'NF>=2 && $1=="U"{print $2}' | sort -u) \
                      <("$nm_tool" --defined-only "$lib" | awk 'NF>=3{print $3}' | sort -u) | tr '\n' ' ')
  echo "$lib: external references: ${external:-none}"
  return $status
}

mode="${1:-}"
case "$mode" in
  arm)
    core_dir="$2"
    out_dir="$3"
    cxx=arm-none-eabi-g++
    command -v "$cxx" >/dev/null || { echo "FAIL: $cxx not found (tools/install-deps)" >&2; exit 1; }
    mkdir -p "$out_dir"
    rm -f "$out_dir"/*.o "$out_dir"/*.su "$out_dir"/libhalemu_fw_core_arm.a
    flags=(-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
           -std=c++17 -O2 -fno-exceptions -fno-rtti -fno-threadsafe-statics
           -ffunction-sections -fdata-sections -specs=nano.specs -fstack-usage
           -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
           -Wdouble-promotion -Werror -I"$core_dir/include")
    for src in "$core_dir"/src/*.cpp; do
      obj="$out_dir/$(basename "${src%.cpp}").o"
      "$cxx" "${flags[@]}" -c "$src" -o "$obj"
    done
    arm-none-eabi-ar rcs "$out_dir/libhalemu_fw_core_arm.a" "$out_dir"/*.o
    # the objects must be Thumb code with the hard-float ABI
    if ! arm-none-eabi-readelf -A "$out_dir/controller.o" | grep -q "Tag_ABI_VFP_args: VFP registers"; then
      echo "FAIL: objects are not built for the hard-float ABI" >&2
      exit 1
    fi
    check_symbols arm-none-eabi-nm "$out_dir/libhalemu_fw_core_arm.a"
    # stack: no frame may be dynamic or larger than 2 kB (the MCU task stack is small)
    worst=$(cat "$out_dir"/*.su | sort -t$'\t' -k2 -n | tail -1)
    echo "arm largest stack frame: $worst"
    if grep -q "dynamic" "$out_dir"/*.su; then
      echo "FAIL: a function has a dynamic stack frame" >&2
      exit 1
    fi
    if [[ $(echo "$worst" | cut -f2) -gt 2048 ]]; then
      echo "FAIL: stack frame above 2048 B" >&2
      exit 1
    fi
    arm-none-eabi-size -t "$out_dir/libhalemu_fw_core_arm.a" | tail -1 | \
      awk '{print "arm text " $1 " B, data " $2 " B, bss " $3 " B"}'
    ;;
  host)
    check_symbols nm "$2"
    ;;
  selftest)
    # the checker itself must catch a heap, an exception and a global
    tmp=$(mktemp -d)
    trap 'rm -rf "$tmp"' EXIT
    printf '%s\n' '#include <stdexcept>' 'int g_counter;' \
      'int* Make(int n) { ++g_counter; if (n < 0) throw std::runtime_error("x"); return new int[n]; }' \
      > "$tmp/bad.cpp"
    c++ -std=c++17 -c "$tmp/bad.cpp" -o "$tmp/bad.o"
    ar rcs "$tmp/libbad.a" "$tmp/bad.o"
    if check_symbols nm "$tmp/libbad.a" 2>"$tmp/err"; then
      echo "FAIL: the checker accepted a library using new/throw/a global" >&2
      exit 1
    fi
    for needle in _Znam __cxa_throw __cxa_allocate_exception g_counter; do
      grep -q "$needle" "$tmp/err" || { echo "FAIL: checker missed $needle" >&2; exit 1; }
    done
    echo "checker rejects new[], throw and a global, as it should"
    ;;
  *)
    echo "usage: $0 arm <core-dir> <out-dir> | host <static-library> | selftest" >&2
    exit 2
    ;;
esac
echo "OK"
