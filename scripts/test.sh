#!/usr/bin/env bash
# Runs every test of the project: Rust (unit, integration, doc) and the pytest suites that check
# our FMUs, SSPs and rigid-body library against fmpy, fmutool, libcosim and Pinocchio.
# Installs what it needs by itself: a Python venv in .venv with tests/python/requirements.txt.
set -euo pipefail
cd "$(dirname "$0")/.."

# Every test must run: with REQUIRE_ALL=1 a Rust test whose prerequisite (gcc, a tmpfs) is missing
# fails naming it, and pytest turns every skip into a failure unless it is on the allow-list in
# docs/testing.md. REQUIRE_ALL=0 ./scripts/test.sh lets them skip (each says so).
export REQUIRE_ALL="${REQUIRE_ALL:-1}"

venv=.venv
req=tests/python/requirements.txt
stamp="$venv/.requirements.sha256"
want=$(cat "$req" python/pyproject.toml | sha256sum | cut -d' ' -f1)
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "== creating Python test venv in $venv"
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet pip==26.3.1
    "$venv/bin/pip" install --quiet -r "$req"
    # The sweep package (python/dualarm_sweep), from this checkout, with the pinned deps above.
    "$venv/bin/pip" install --quiet --no-deps --no-build-isolation -e python
    echo "$want" > "$stamp"
fi

# Chromium (Debian package) for the headless test of the 3-D view (tests/python/test_view.py),
# installed when missing and we may (root, apt-get present). Once it is there the test must run:
# REQUIRE_CHROMIUM makes its absence a failure instead of a skip; when it cannot be installed
# the skip is the one allowed by docs/testing.md's allow-list.
if ! command -v chromium >/dev/null 2>&1 && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "== installing chromium (apt) for the 3-D view test"
    chromium_log=$(mktemp)
    if ! { DEBIAN_FRONTEND=noninteractive apt-get update -qq &&
           DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium; } \
           >"$chromium_log" 2>&1; then
        echo "warning: could not install chromium (see $chromium_log); test_view.py will skip"
    fi
fi
if command -v chromium >/dev/null 2>&1; then
    export REQUIRE_CHROMIUM=1
fi

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --workspace --all-targets --all-features -- -D warnings
echo "== cargo test"
cargo test --workspace
echo "== building FMUs (cargo xtask fmus)"
cargo xtask fmus
echo "== pytest (REQUIRE_ALL=$REQUIRE_ALL; -rs lists every skip with its reason)"
PATH="$PWD/$venv/bin:$PATH" "$venv/bin/python" -m pytest -q -rs tests/python "$@"
