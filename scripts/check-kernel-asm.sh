#!/usr/bin/env bash
# Checks the pair kernel in the generated code of a release `formica`: its AVX
# function must hold packed square roots and divisions (the lanes really are
# vectors) and no fused multiply-add or approximate reciprocal (either would
# change the bits between CPUs). Usage: scripts/check-kernel-asm.sh [BINARY]
set -euo pipefail
bin="${1:-${CARGO_TARGET_DIR:-target}/release/formica}"
command -v objdump >/dev/null || { echo "check-kernel-asm: objdump (binutils) is needed" >&2; exit 1; }
asm=$(objdump -d --no-show-raw-insn "$bin" | awk '/pairs3x868avx_pass.*>:$/ {on = 1} on && /^$/ {on = 0} on')
[ -n "$asm" ] || { echo "check-kernel-asm: no AVX pair pass found in $bin" >&2; exit 1; }
sqrt=$(grep -c 'vsqrtps.*%ymm' <<<"$asm" || true)
div=$(grep -c 'vdivps.*%ymm' <<<"$asm" || true)
bad=$(grep -cE 'vfmadd|vfmsub|vfnmadd|vfnmsub|vrsqrt|vrcp' <<<"$asm" || true)
echo "pair kernel (AVX): $sqrt packed sqrt, $div packed div, $bad FMA or approximate reciprocals"
[ "$sqrt" -ge 6 ] && [ "$div" -ge 6 ] && [ "$bad" -eq 0 ]
