#!/usr/bin/env bash
# No conditional branches in the generated code: builds tests/no-branch (the generated
# functions of the paper's plant, the two-link wall arm, the three-link arm and the
# 4-link chain as #[no_mangle] exports, f64 and f32) with --release, disassembles the
# library with objdump and fails if any of
# those functions, or anything they call, contains a conditional jump. Calls into libm
# (sin, cos, sincos, ...) are allowed and listed. Run from .ci/run; needs x86-64.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"

if [ "$(uname -m)" != x86_64 ]; then
    echo "tests/no-branch/check.sh: the check reads x86-64 assembly; this is $(uname -m)" >&2
    exit 1
fi
if ! command -v objdump >/dev/null 2>&1; then
    echo "tests/no-branch/check.sh: objdump not found; installing binutils"
    apt-get update -qq && apt-get install -y -qq binutils >/dev/null
fi

# Share the workspace's target directory, and so its derivation cache (<target>/vsc);
# CasADi's environment is the user's one.
target="${CARGO_TARGET_DIR:-$root/target}"
cargo build --release --manifest-path "$here/Cargo.toml" --target-dir "$target"
python3 "$here/check_branches.py" "$target/release/libvsc_no_branch.so"
# With vsc's branch-free sine and cosine: no call at all, so no law's time depends on
# its input.
cargo build --release --manifest-path "$here/Cargo.toml" --target-dir "$target" \
    --features branch-free-trig
python3 "$here/check_branches.py" --no-calls "$target/release/libvsc_no_branch.so"
