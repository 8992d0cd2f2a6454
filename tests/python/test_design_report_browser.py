"""The report of the example design study (examples/studies/torso_springs.yaml) in a real headless
browser: Debian's chromium driven by Playwright, as tests/python/test_report_browser.py.

The study runs end to end first (`seapkm design ... --workers 2`, 31 motions, 405 designs). Checks:
no console errors, no request other than the file itself, every figure decodes and is not blank,
the recommended design shows its margins for every limit, the Pareto and infeasible tables hold
the designs of designs.csv, sorting a column orders it, the limiting-figure filter filters, the
closed-loop runs of the three best candidates are listed.
Skipped (with the reason) when chromium, playwright or Dask is absent. Runtime about 20 s.
"""

from __future__ import annotations

import csv
import io
import os

import numpy as np
import pytest

from pkm_references import ROOT

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
STUDY = os.path.join(ROOT, "examples", "studies", "torso_springs.yaml")

if not os.path.exists(CHROMIUM):
    pytest.skip(f"{CHROMIUM} not installed (run tests/browser/install_browser.sh)", allow_module_level=True)
playwright_api = pytest.importorskip("playwright.sync_api", reason="playwright (PyPI) not installed")
pytest.importorskip("dask.distributed", reason="dask[distributed] not installed (pip install 'seapkm[design]')")


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    from seapkm.cli import main

    folder = str(tmp_path_factory.mktemp("design_report"))
    assert main(["design", STUDY, "--out", folder, "--workers", "2"]) == 0
    return folder


@pytest.fixture(scope="module")
def designs(out):
    with open(os.path.join(out, "designs.csv")) as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def page(out):
    with playwright_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        context = browser.new_context(viewport={"width": 1400, "height": 900})
        pg = context.new_page()
        pg.console_errors, pg.requests = [], []
        pg.on("console", lambda m: pg.console_errors.append(m.text) if m.type == "error" else None)
        pg.on("pageerror", lambda e: pg.console_errors.append(f"uncaught: {e}"))
        pg.on("request", lambda r: pg.requests.append(r.url))
        pg.report_path = os.path.join(out, "report.html")
        pg.goto("file://" + pg.report_path)
        pg.wait_for_function("window.seapkmDesign !== undefined", timeout=10_000)
        yield pg
        browser.close()


def _pixels(png: bytes) -> np.ndarray:
    import matplotlib.image as mpimg

    return mpimg.imread(io.BytesIO(png), format="png")[..., :3]


def test_outputs_beside_the_report(out):
    names = set(os.listdir(out))
    assert {"report.html", "designs.csv", "pareto.png", "limiting.png", "feasible_K_rear_K_other.png",
            "feasible_K_rear_M_m.png", "feasible_K_other_M_m.png", "results"} <= names


def test_page_loads_without_console_errors_or_requests(page):
    page.wait_for_timeout(300)
    assert page.console_errors == []
    assert [u for u in page.requests if not u.startswith("data:")] == ["file://" + page.report_path]


def test_every_figure_decodes_and_draws(page):
    imgs = page.locator("#figure-grid img")
    n = imgs.count()
    assert n == 5  # three heat maps, the Pareto front, the limiting figures
    for k in range(n):
        img = imgs.nth(k)
        assert img.evaluate("i => i.complete && i.naturalWidth > 100 && i.naturalHeight > 100"), k
        px = _pixels(img.screenshot())
        assert px.std() > 0.05, k


def test_recommended_design_with_margins(page, designs):
    rec = [d for d in designs if d["recommended"] == "1"]
    assert len(rec) == 1 and rec[0]["feasible"] == "1"
    rows = page.locator("#margin-table tr")
    assert rows.count() == 1 + 5  # header + the five limits of the study
    text = page.inner_text("#rec-body")
    for name in ("K_rear", "K_other", "M_m", "peak_tau", "peak_deflection"):
        assert name in text
    margins = [float(t.split()[0]) for t in page.locator("#margin-table td:nth-child(4)").all_inner_texts()]
    assert min(margins) == pytest.approx(100 * float(rec[0]["min_margin"]), abs=0.06)
    assert all(m >= 0 for m in margins)


def test_tables_hold_the_designs(page, designs):
    n_pareto = sum(d["pareto"] == "1" for d in designs)
    n_bad = sum(d["feasible"] == "0" for d in designs)
    assert n_pareto > 1 and n_bad > 1
    assert page.locator("#pareto-table tbody tr").count() == n_pareto
    assert page.locator("#infeasible-table tbody tr").count() == min(n_bad, 500)
    assert f"{n_bad} infeasible designs" in page.inner_text("#infeasible-hint")


def test_sorting_and_filtering(page):
    # sort the Pareto table by its first column (K_rear), both ways
    page.locator("#pareto-table th").nth(0).click()
    up = [float(x) for x in page.locator("#pareto-table tbody td:nth-child(1)").all_inner_texts()]
    assert up == sorted(up)
    page.locator("#pareto-table th").nth(0).click()
    down = [float(x) for x in page.locator("#pareto-table tbody td:nth-child(1)").all_inner_texts()]
    assert down == sorted(up, reverse=True)
    total = page.locator("#infeasible-table tbody tr").count()
    options = page.locator("#limit-filter option").all_inner_texts()
    assert len(options) >= 2
    page.select_option("#limit-filter", options[1])
    shown = page.locator("#infeasible-table tbody td:nth-child(4)").all_inner_texts()
    assert 0 < len(shown) < total and set(shown) == {options[1]}
    assert page.console_errors == []


def test_closed_loop_table(page, out):
    assert page.locator("#closed-loop").is_visible()
    with open(os.path.join(out, "closed_loop.csv")) as f:
        runs = list(csv.DictReader(f))
    assert len(runs) == 3 and runs[0]["rank"] == "1"
    assert page.locator("#closed-loop-table tbody tr").count() == 3
    stable = page.locator("#closed-loop-table tbody td:last-child").all_inner_texts()
    assert stable == ["yes" if r["stable"] == "1" else stable[k] for k, r in enumerate(runs)]
