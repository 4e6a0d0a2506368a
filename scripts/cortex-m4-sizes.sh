#!/usr/bin/env bash
# Flash, RAM and stack of one agent's exported controller on a Cortex-M4F
# (docs/deploy.md, "On a Cortex-M4F"): `petune export --format c --follower I`
# cross-compiled with arm-none-eabi-gcc -mcpu=cortex-m4 -mfpu=fpv4-sp-d16
# -mfloat-abi=hard -Os, for the paper example and a generated 16-follower
# network, double and float. Prints a Markdown table.
#
#   scripts/cortex-m4-sizes.sh [BUILD_DIR]      (default: build)
#
# library: petune_controller.o alone (text includes the constant tables);
# RAM: sizeof petune_controller_t + petune_sensor_t + petune_grid_t (the
# caller's statics); stack: the deepest call chain of the library
# (-fstack-usage: advance -> rhs -> omega); firmware: the one-agent wiring
# of docs/deploy.md with stub peripherals (tests/codegen/cortex_m4/
# agent_stubs.c) linked against newlib-nano with --gc-sections; d-routines:
# the __aeabi_d* soft-double routines in that firmware.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
petune="$root/$build/cli/petune"
board="$root/tests/codegen/cortex_m4"
for tool in arm-none-eabi-gcc arm-none-eabi-size arm-none-eabi-nm; do
  command -v "$tool" >/dev/null || {
    echo "$tool not found: scripts/install-deps.sh installs gcc-arm-none-eabi" >&2
    exit 1
  }
done
[ -x "$petune" ] || { echo "$petune not built" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
arm=(arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -Os -std=c99
     -Wall -Wextra -Werror)
"$petune" generate small-world -N 16 -o "$work/net16.json" 2>/dev/null

# The follower with the most in-neighbours (the largest agent).
largest() {
  python3 -c 'import json,sys
d=json.load(open(sys.argv[1]))["system"]["graph"]["edges"]
n={}
for j,i in d: n[i]=n.get(i,0)+1
print(max(n,key=lambda i:(n[i],-i)) if n else 1)' "$1"
}

# The wiring of docs/deploy.md, as the tests compile it.
sed -n '/^static petune_controller_t ctrl;/,/^```/p' "$root/docs/deploy.md" | sed '$d' \
  > "$work/wiring.c"

echo "| problem | agent | real | library text | library data+bss | RAM (ctrl+sensor+grid) | stack | firmware text | firmware data+bss | __aeabi_d* |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for problem in "$root/examples/paper/problem.json" "$work/net16.json"; do
  name=$( [ "$problem" = "$work/net16.json" ] && echo "small-world N=16" || echo "paper" )
  agent=$(largest "$problem")
  for real in float double; do
    d="$work/$name-$real"
    mkdir -p "$d"
    "$petune" export "$problem" --format c --follower "$agent" --real "$real" -o "$d" 2>/dev/null
    (
      cd "$d"
      "${arm[@]}" -fstack-usage -ffunction-sections -fdata-sections -c petune_controller.c
      read -r text data bss _ < <(arm-none-eabi-size petune_controller.o | tail -1)
      cat > sizes.c <<'C'
#include "petune_controller.h"
petune_controller_t size_controller;
petune_sensor_t size_sensor;
petune_grid_t size_grid;
C
      "${arm[@]}" -c sizes.c
      read -r _ _ ram _ < <(arm-none-eabi-size sizes.o | tail -1)  # .bss: the three statics
      stack=$(awk -F'\t' '$1 ~ /petune_controller_advance|petune_rhs|petune_omega/ { s += $2 }
                         END { print s }' petune_controller.su)
      { echo '#include "agent_stubs.h"'; cat "$work/wiring.c"; } > agent.c
      "${arm[@]}" -I. -I"$board" -ffunction-sections -fdata-sections -Wl,--gc-sections \
        petune_controller.c agent.c "$board/agent_stubs.c" --specs=nano.specs --specs=nosys.specs \
        -lm -o firmware.elf
      read -r ftext fdata fbss _ < <(arm-none-eabi-size firmware.elf | tail -1)
      doubles=$(arm-none-eabi-nm firmware.elf | grep -c ' __aeabi_d' || true)
      echo "| $name | $agent | $real | $text | $((data + bss)) | $ram | $stack | $ftext | $((fdata + fbss)) | $doubles |"
    )
  done
done
