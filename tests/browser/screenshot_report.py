"""Screenshot of a report.html in headless chromium (e.g. the README picture).

    .venv/bin/python tests/browser/screenshot_report.py out/demo/report.html docs/images/report.png [--full]
    .venv/bin/python tests/browser/screenshot_report.py --examples out/screenshots   # every example model

Pauses the animation at a quarter of the motion so the picture is reproducible. With --examples:
solves every model in examples/models along its trajectory (the pairs below), writes each report
to DIR/<model>/report.html and its screenshot to DIR/<model>.png. Console errors of the page are
printed and make the exit code 1.
"""

import argparse
import os
import sys

from playwright.sync_api import sync_playwright

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
EXAMPLES = [("planar_3rrr", "planar_3rrr_circle"), ("five_bar", "five_bar_circle"), ("delta_3ruu", "delta_pick"),
            ("planar_4rrr_redundant", "planar_4rrr_circle"), ("recupera_torso", "torso_rehab")]


def screenshot(browser, report, png, full=False, width=1440, height=900) -> list:
    """Write the screenshot; returns the page's console errors."""
    page = browser.new_page(viewport={"width": width, "height": height})
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(f"uncaught: {e}"))
    page.goto("file://" + os.path.abspath(report))
    page.wait_for_function("window.seapkmReport !== undefined")
    page.evaluate("""() => { const r = window.seapkmReport; r.play(false);
        const t = JSON.parse(document.getElementById('report-data').textContent).anim.t;
        r.seek(t[Math.floor(t.length / 4)]); }""")
    os.makedirs(os.path.dirname(os.path.abspath(png)), exist_ok=True)
    page.screenshot(path=png, full_page=full)
    page.close()
    print(f"wrote {png}")
    for e in errors:
        print(f"  console error: {e}", file=sys.stderr)
    return errors


def example_reports(out_dir: str) -> list:
    """Solve and report every example model; returns [(report.html, png)]."""
    import seapkm
    from seapkm.report import read_results, write_report

    done = []
    for name, traj in EXAMPLES:
        model = seapkm.load_model(os.path.join(ROOT, "examples", "models", f"{name}.yaml"))
        trajectory = seapkm.load_trajectory(os.path.join(ROOT, "examples", "trajectories", f"{traj}.yaml"))
        folder = os.path.join(out_dir, name)
        os.makedirs(folder, exist_ok=True)
        seapkm.solve(model, trajectory).to_csv(os.path.join(folder, "results.csv"))
        table = read_results(os.path.join(folder, "results.csv"), model)
        write_report(folder, table, model, png=False, note=f"{traj}.yaml")
        done.append((os.path.join(folder, "report.html"), os.path.join(out_dir, f"{name}.png")))
    return done


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("report", nargs="?")
    p.add_argument("png", nargs="?")
    p.add_argument("--examples", metavar="DIR", help="report and screenshot every example model into DIR")
    p.add_argument("--full", action="store_true", help="the whole page, not the first screen")
    p.add_argument("--width", type=int, default=1440)
    p.add_argument("--height", type=int, default=900)
    a = p.parse_args()
    if a.examples:
        jobs = example_reports(a.examples)
    elif a.report and a.png:
        jobs = [(a.report, a.png)]
    else:
        p.error("give REPORT PNG or --examples DIR")
    errors = []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        for report, png in jobs:
            errors += screenshot(browser, report, png, a.full, a.width, a.height)
        browser.close()
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
