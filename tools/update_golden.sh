#!/usr/bin/env bash
# Refreshes the golden files of tests/golden/ from the built command, on purpose only
# (docs/architecture.md, "Golden files": when a change of a number is legitimate). Runs the
# Golden.* tests with SINSALIGN_UPDATE_GOLDEN=1, which write the files instead of comparing,
# then shows what changed; commit the new files with a message that says why.
# usage: tools/update_golden.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
SINSALIGN_UPDATE_GOLDEN=1 "$build/sinsalign_tests" --gtest_filter='Golden.Seed*'
"$build/sinsalign_tests" --gtest_filter='Golden.*'
git --no-pager diff --stat -- tests/golden || true
