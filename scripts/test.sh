#!/usr/bin/env bash
# Sets up everything and runs every test: the C++ tests (ctest, under
# ASan + UBSan), the installed C++ package through examples/consumer, the
# Python tests (pytest + hypothesis) against the installed Python package, and
# the documentation build (warnings are errors).
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step prints when it starts, so a slow CI run shows where its time went.
step() { echo "== $* (at ${SECONDS} s)"; }
step "system packages"
bash scripts/install-deps.sh
. scripts/venv.sh
# The wheel is built in build/ci, a CMake tree kept for the installed C++
# package below (the library compiles once for both).
step "pip install (builds the wheel in build/ci)"
python3 -m pip install -q -C build-dir=build/ci ".[test,docs]"

# The C++ tests run once, in a build under AddressSanitizer (with leak checks)
# and UBSan: the Python tests and the consumer already exercise the optimised
# library, and compiling the C++ tests twice cost more than any other step.
# It is the slowest build, so it compiles on one core in the background while
# the consumer, the Python tests and the docs run on the other. -O1 is what
# ASan's documentation recommends; -g1 (line tables) is all the sanitizers'
# stack traces need (UBSan's checks: see TGQ_SANITIZE in CMakeLists.txt).
cmake -S . -B build/asan -DTGQ_BUILD_TESTS=ON -DTGQ_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" > build/asan-configure.log
# setsid: its own process group, so that it can be stopped whole (below).
step "sanitizer build started in the background"
setsid cmake --build build/asan -j1 --target tgq_tests > build/asan-build.log 2>&1 &
asan_build=$!

# Public headers need only the standard library and Eigen, and the umbrella
# tgq/tgq.hpp includes every one of them.
for h in cpp/include/tgq/*.hpp; do
  other=$(grep -E '^[[:space:]]*#[[:space:]]*include' "$h" \
    | grep -vE '#[[:space:]]*include[[:space:]]*(<[a-z_]+>|<Eigen/[A-Za-z]+>|"tgq/[a-z0-9_]+\.hpp")' || true)
  if [[ -n $other ]]; then
    echo "$h may include only the standard library, Eigen and tgq/: $other" >&2; exit 1
  fi
  if [[ $h != */tgq.hpp ]] && ! grep -q "^#include \"tgq/${h##*/}\"" cpp/include/tgq/tgq.hpp; then
    echo "cpp/include/tgq/tgq.hpp does not include $h" >&2; exit 1
  fi
done


# The installed C++ package: a separate project finds it through
# CMAKE_PREFIX_PATH alone and must give Python's answers.
step "installed C++ package through examples/consumer"
rm -rf build/prefix build/consumer
cmake --install build/ci --prefix "$PWD/build/prefix" --component development
cmake -S examples/consumer -B build/consumer -DCMAKE_PREFIX_PATH="$PWD/build/prefix"
cmake --build build/consumer -j"$(nproc)"
python3 -P - build/consumer/tgq_consumer tests/data/grasps/paper/*.json <<'PY'
import json, subprocess, sys
from fractions import Fraction

consumer, files = sys.argv[1], sys.argv[2:]

def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True)

def tgq_cli(*args):
    return run([sys.executable, "-P", "-m", "tgq.cli", "quality", *args])

assert len(files) == 4, files
for path in files:
    # Exact only on the two-finger grasps: the three-finger ones take a minute.
    for flags in ([], ["--exact"]) if "2finger" in path else ([],):
        out = run([consumer, path, *flags])
        assert out.returncode == 0, out.stderr
        got = dict(line.split(" ", 1) for line in out.stdout.splitlines())
        ref = json.loads(tgq_cli(path, "--json", *flags).stdout)
        q = float(got["quality"])
        assert abs(q - ref["quality"]) <= 1e-12 * abs(ref["quality"]), (path, flags, q, ref["quality"])
        assert got["force_closure"] == str(ref["force_closure"]).lower(), (path, got, ref["force_closure"])
        if flags:
            assert Fraction(got["quality_squared_exact"]) == Fraction(ref["quality_squared_exact"]), path
        print(f"consumer {' '.join([path, *flags])}: quality {q!r}, as Python")

# Bad input: the same one-line message and exit status 2.
bad = "build/consumer/bad.json"
with open(bad, "w") as f:
    json.dump({"format": "tgq-grasp/1", "grasp": {"torque_scale": 1}, "fingers": [], "contacts": []}, f)
out, ref = run([consumer, bad]), tgq_cli(bad)
assert out.returncode == ref.returncode == 2, (out.returncode, ref.returncode)
assert out.stderr == ref.stderr and out.stderr.count("\n") == 1, (out.stderr, ref.stderr)
print(f"consumer {bad}: {out.stderr.strip()}")
PY

# Hypothesis runs derandomized (profile "ci" in tests/conftest.py) and the fuzz
# test on a fixed seed, so a failure here repeats anywhere with the same seed.
# The randomized, larger search is run by hand (see tests/conftest.py):
#   TGQ_HYPOTHESIS_PROFILE=explore TGQ_FUZZ_SEED=$RANDOM TGQ_FUZZ_CASES=50000 python3 -P -m pytest -q tests
export TGQ_HYPOTHESIS_PROFILE=ci TGQ_FUZZ_SEED="${TGQ_FUZZ_SEED:-0}"
echo "hypothesis profile: $TGQ_HYPOTHESIS_PROFILE (derandomized); fuzz seed: $TGQ_FUZZ_SEED"

# -P: do not put the source tree first on sys.path, so the tests import the
# installed package (with its compiled core), not ./tgq.
step "pytest"
python3 -P -m pytest -q --durations=15 tests

# The documentation (docs/, Sphinx + MyST): the Python API from the installed package's
# docstrings, the C++ API from the public headers, the CLI from its parsers; any warning
# (a broken docstring, an undocumented public C++ function) fails the build.
step "docs"
python3 -P -m sphinx -W --keep-going -q -b html docs build/docs

# pytest and the docs are done: stop the one-core sanitizer build (make deletes a half-built
# object) and finish it on both cores; what it compiled so far is kept.
step "sanitizer build finished on every core"
kill -TERM -- "-$asan_build" 2>/dev/null || true
wait "$asan_build" 2>/dev/null || true
cmake --build build/asan -j"$(nproc)" --target tgq_tests >> build/asan-build.log 2>&1 || { tail -50 build/asan-build.log; exit 1; }
step "C++ tests (ctest) under ASan + UBSan"
(cd build/asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --output-on-failure -j"$(nproc)")
step "all passed"
