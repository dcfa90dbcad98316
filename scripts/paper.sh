#!/usr/bin/env bash
# Sets up everything and reproduces the paper: tables, figures, report.
# Output: paper-results/ (report.md, results.json, PNG figures); rerunning
# resumes from paper-results/study.sqlite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
. scripts/venv.sh
python3 -m pip install -q ".[paper]"
tgq paper --out "${1:-paper-results}"
