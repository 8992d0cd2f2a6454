#!/bin/sh
# Headless browser for tests/python/test_report_browser.py: Debian's chromium, driven by Playwright
# for Python (never `playwright install`, which downloads its own browser builds).
# Idempotent: does nothing when /usr/bin/chromium is already there.
set -e
if [ -x /usr/bin/chromium ]; then
    exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
    SUDO=sudo
else
    SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq chromium >/dev/null
/usr/bin/chromium --version
