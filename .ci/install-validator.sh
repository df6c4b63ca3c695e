#!/usr/bin/env bash
# Installs the pinned Khronos glTF-Validator (npm package `gltf-validator`, see
# .ci/package-lock.json) into .ci/node_modules, for tests/export_validator.rs.
# Called by .ci/run; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v npm >/dev/null 2>&1; then
  echo "install-validator: npm not found; the glTF validation test will fail in CI" >&2
  exit 1
fi
npm ci --prefix .ci --no-audit --no-fund
