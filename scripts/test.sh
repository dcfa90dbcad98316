#!/usr/bin/env bash
# Sets up everything and runs every test: the C++ tests (ctest) and the
# Python tests (pytest + hypothesis) against the installed package.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
python3 -m pip install -q --upgrade pip
python3 -m pip install -q ".[test]"
cmake -S . -B build/ctest -DTGQ_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release
cmake --build build/ctest -j"$(nproc)" --target tgq_tests
(cd build/ctest && ctest --output-on-failure)
# -P: do not put the source tree first on sys.path, so the tests import the
# installed package (with its compiled core), not ./tgq.
python3 -P -m pytest -q tests
