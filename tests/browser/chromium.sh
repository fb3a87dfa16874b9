#!/usr/bin/env bash
# Headless Chromium for the report test: prints its path, installing Debian's chromium if absent.
# Exits 3 with the reason on stderr where it cannot be installed (not root, no apt-get).
set -euo pipefail
for exe in chromium chromium-browser; do
    if command -v "$exe" >/dev/null; then command -v "$exe"; exit 0; fi
done
[ -z "${VBISHM_NO_SYSTEM_INSTALL:-}" ] || { echo "chromium is not installed and VBISHM_NO_SYSTEM_INSTALL is set" >&2; exit 3; }
[ "$(id -u)" = 0 ] || { echo "chromium is not installed and this is not root" >&2; exit 3; }
command -v apt-get >/dev/null || { echo "chromium is not installed and there is no apt-get" >&2; exit 3; }
echo "installing chromium from Debian" >&2
# the test runs beside others (pytest-xdist): one apt at a time (tests/cluster/slurm.sh too)
flock /var/lock/vbishm-apt.lock sh -c 'apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -qq -o DPkg::Lock::Timeout=600 chromium' >&2
command -v chromium
