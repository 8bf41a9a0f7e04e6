#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Configures, builds and runs every test (the README's test command).
# Under CI (CI=true) warnings are errors.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
[[ "${CI:-}" == "true" ]] && werror=ON
cmake --preset release -DFOLLOWD_WERROR=$werror
cmake --build --preset release -j "$(nproc)"
ctest --preset release "$@"
