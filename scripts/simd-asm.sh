#!/usr/bin/env bash
# Shows that the batched Euler kernel is vectorised: emits the assembly of csea-dynamics and counts,
# in the blocks compiled for each instruction set (avx512_block, avx2_block), the packed (SIMD)
# divisions and square roots of the step loop, any fused multiply-adds (there must be none: the scalar reference has none) and AVX2 masked
# stores (vmaskmovpd, microcoded and slow on AMD Zen: the AVX2 build avoids them).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo rustc --release -q -p csea-dynamics --lib -- --emit asm -C codegen-units=1
asm=$(ls -t target/release/deps/csea_dynamics-*.s | head -1)
for f in avx512_block avx2_block; do
  body=$(awk "/^_ZN13csea_dynamics5batch[0-9]*${f}/,/\.cfi_endproc/" "$asm")
  count() { grep -cE "$1" <<<"$body" || true; }
  echo "$f: $(count 'vdivpd.*zmm') vdivpd zmm, $(count 'vsqrtpd.*zmm') vsqrtpd zmm," \
    "$(count 'vdivpd.*ymm') vdivpd ymm, $(count 'vsqrtpd.*ymm') vsqrtpd ymm," \
    "$(count 'vfmadd|vfmsub|vfnmadd') fused multiply-adds, $(count 'vmaskmovpd') vmaskmovpd"
done
# The .s file came from a different codegen-units setting: make the next normal build relink it.
touch crates/dynamics/src/lib.rs
