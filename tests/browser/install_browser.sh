#!/bin/sh
# Headless browser for tests/python/test_report_browser.py: Debian's chromium, driven by Playwright
# for Python (never `playwright install`, which downloads its own browser builds).
# Idempotent: does nothing when /usr/bin/chromium is already there. Without root it prints what to
# run and the browser tests skip (exit 0: the rest of `make test` still runs).
sh "$(dirname "$0")/../system/apt_install.sh" "browser test" /usr/bin/chromium chromium || exit 0
/usr/bin/chromium --version
