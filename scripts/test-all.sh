#!/usr/bin/env bash
# Runs every test of the project: the Rust workspace (core, FMUs through their C ABI, rapier
# plugin, full car), the cross-tool Python tests (fmpy, libcosim) and the Python package's
# tests (pip install ./python). Installs what it needs:
# a Python venv at .venv with the pinned importers, and Chromium for the replay-page test.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

step() { printf '\n==> %s\n' "$*"; }

step "build (release)"
cargo build --release --workspace

step "package the FMUs into target/fmu/"
cargo run --release -p suspension-fmu --bin package-fmu

if ! command -v chromium >/dev/null 2>&1; then
  step "install Chromium (headless replay test)"
  if [ "$(id -u)" = 0 ]; then
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null
  else
    echo "chromium is missing and this is not root: the replay test will say so" >&2
  fi
fi

step "Rust tests"
cargo test --release --workspace

step "Python venv with fmpy, libcosimpy, numpy, pytest"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt

step "Python package: pip install ./python (maturin builds the PyO3 extension in release, ~1-2 min)"
.venv/bin/pip install --quiet --disable-pip-version-check ./python

step "Python cross-tool tests"
export SUSPENSION_BIN="$root/target/release/suspension"
export FMU_DIR="$root/target/fmu"
.venv/bin/python -m pytest tests/python -q
