#!/usr/bin/env bash
# Benchmark of the rigid-body library against Pinocchio's C++ library on the Panda: ns per call
# of forward kinematics, Jacobian, RNEA, CRBA, ABA, gravity (and nonlinear effects), both on the
# same random states in the same run. Not a timed test: run it by hand.
#   scripts/bench-rigid-body.sh [states (1000)] [repeats (300)]
# Needs the test venv (.venv, scripts/test.sh creates it) with `pin`; installs the C++ headers
# Pinocchio needs (cmeel-eigen, cmeel-urdfdom-headers) into it. The C++ program is compiled
# once (3 to 15 min, depending on load) and cached in <target dir>/rigid-body-bench/, keyed by its source hash.
set -euo pipefail
cd "$(dirname "$0")/.."
states=${1:-1000}
repeats=${2:-300}

venv=.venv
if [ ! -x "$venv/bin/python" ]; then
    echo "no $venv: run scripts/test.sh once to create the test venv" >&2
    exit 1
fi
prefix=$("$venv/bin/python" -c 'import cmeel, sys; print(cmeel.__path__[0] + ".prefix")' 2>/dev/null ||
    "$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"] + "/cmeel.prefix")')
if [ ! -d "$prefix/include/eigen3" ] || [ ! -d "$prefix/include/urdfdom_headers" ]; then
    echo "== installing Pinocchio's C++ header dependencies into $venv"
    "$venv/bin/pip" install --quiet cmeel-eigen cmeel-urdfdom-headers
fi

target=${CARGO_TARGET_DIR:-$(cargo metadata --format-version 1 --no-deps |
    "$venv/bin/python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')}
out="$target/rigid-body-bench"
mkdir -p "$out"
src=fmus/rigid-body/bench/pinocchio_bench.cpp
flags=(-std=c++17 -O3 -DNDEBUG
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
    -DPINOCCHIO_WITH_URDFDOM -DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3
    -DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0 -DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0
    -I"$prefix/include" -I"$prefix/include/eigen3" -I"$prefix/include/urdfdom_headers")
key=$( (cat "$src"; echo "${flags[*]}") | sha256sum | cut -c1-16)
exe="$out/pinocchio_bench-$key"
if [ ! -x "$exe" ]; then
    echo "== compiling $src against Pinocchio (once; 3-15 min)"
    c++ "${flags[@]}" "$src" -o "$exe.tmp" -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
        -lpinocchio_parsers -lpinocchio_default -lurdfdom_model
    mv "$exe.tmp" "$exe"
fi

echo "== building the Rust benchmark (cargo bench -p rigid-body --bench panda)"
cargo bench --quiet --no-run -p rigid-body --bench panda
echo "== Rust and Pinocchio $("$venv/bin/python" -c 'import pinocchio; print(pinocchio.__version__)') C++, alternately 3 times, on the same $states Panda states"
# Alternating runs and keeping each side's best shields the ratio from other load on the machine.
: > "$out/rust.txt"
: > "$out/cpp.txt"
for _ in 1 2 3; do
    cargo bench --quiet -p rigid-body --bench panda -- "$PWD/robots" "$out/states.txt" \
        "$states" "$repeats" >> "$out/rust.txt"
    "$exe" robots/panda.urdf panda_link8 "$out/states.txt" "$repeats" 1 >> "$out/cpp.txt"
done

# Pinocchio's CRBA and ABA come in two conventions (LOCAL, WORLD): compare with the faster.
"$venv/bin/python" - "$out/rust.txt" "$out/cpp.txt" <<'PY'
import sys
def best(path):
    times = {}
    for line in open(path):
        name, ns = line.split()
        times[name] = min(times.get(name, float("inf")), float(ns))
    return times
rust, cpp = best(sys.argv[1]), best(sys.argv[2])
for name in ("crba", "aba"):
    cpp[name] = min(cpp[f"{name}_local"], cpp[f"{name}_world"])
labels = {"fk": "forward kinematics", "jacobian": "Jacobian (tool, base-aligned)",
          "rnea": "RNEA", "crba": "CRBA (mass matrix)", "aba": "ABA (forward dynamics)",
          "gravity": "gravity g(q)", "nle": "nonlinear effects"}
print(f"\n| algorithm | Rust ns/call | Pinocchio ns/call | ratio |")
print(f"|---|---:|---:|---:|")
for key, label in labels.items():
    print(f"| {label} | {rust[key]:.0f} | {cpp[key]:.0f} | {rust[key] / cpp[key]:.2f}x |")
PY
