#!/usr/bin/env bash
# Install PostgreSQL server binaries (initdb, pg_ctl) on Debian/Ubuntu if missing.
#
# Only a fallback: the test extra's `pgserver` package normally brings its own
# PostgreSQL, and tests/store/conftest.py starts a throw-away cluster from either.
# Run as root (CI) or with sudo. Idempotent: does nothing if initdb is found.
set -euo pipefail

if command -v initdb >/dev/null 2>&1 || compgen -G "/usr/lib/postgresql/*/bin/initdb" >/dev/null; then
    echo "install-postgres: PostgreSQL server binaries already present"
    exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends postgresql
ls /usr/lib/postgresql/*/bin/initdb
