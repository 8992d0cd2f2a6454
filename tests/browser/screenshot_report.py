"""Screenshot of a report.html in headless chromium (e.g. the README picture).

    .venv/bin/python tests/browser/screenshot_report.py out/demo/report.html docs/images/report.png [--full]

Pauses the animation at a quarter of the motion so the picture is reproducible.
"""

import argparse
import os
import sys

from playwright.sync_api import sync_playwright

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("report")
    p.add_argument("png")
    p.add_argument("--full", action="store_true", help="the whole page, not the first screen")
    p.add_argument("--width", type=int, default=1440)
    p.add_argument("--height", type=int, default=900)
    a = p.parse_args()
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        page = browser.new_page(viewport={"width": a.width, "height": a.height})
        page.goto("file://" + os.path.abspath(a.report))
        page.wait_for_function("window.seapkmReport !== undefined")
        page.evaluate("""() => { const r = window.seapkmReport; r.play(false);
            const t = JSON.parse(document.getElementById('report-data').textContent).anim.t;
            r.seek(t[Math.floor(t.length / 4)]); }""")
        os.makedirs(os.path.dirname(os.path.abspath(a.png)), exist_ok=True)
        page.screenshot(path=a.png, full_page=a.full)
        browser.close()
    print(f"wrote {a.png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
