"""report.html in a real headless browser: Debian's chromium driven by Playwright for Python.

Checks: no console errors, no request other than the file itself, the 3D scene and the plots
draw (screenshots are not blank), the animation advances when played and stops when paused, the
slider moves it. Then the report of every example model (and a mixed prismatic/revolute model
with a passive limb): no console errors, every limb drawn in its identity colour in the 3D view,
planar models seen from above, every plot drawn; the scene screenshots go to $SEAPKM_SCREENSHOTS
when set (to look at them). Skipped (with the reason) only when /usr/bin/chromium or playwright is
absent: tests/browser/install_browser.sh installs chromium. Runtime about 15 s (short reports,
browser start, a few waits of a second).
"""

from __future__ import annotations

import io
import os

import numpy as np
import pytest

import seapkm
from pkm_references import torso_model, torso_point_to_point
from seapkm.report import read_results, write_report

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]

if not os.path.exists(CHROMIUM):
    pytest.skip(f"{CHROMIUM} not installed (run tests/browser/install_browser.sh)", allow_module_level=True)
playwright_api = pytest.importorskip("playwright.sync_api", reason="playwright (PyPI) not installed")


@pytest.fixture(scope="module")
def report_path(tmp_path_factory):
    """A report of the torso model along the shipped-style point-to-point motion."""
    folder = str(tmp_path_factory.mktemp("browser"))
    from types import SimpleNamespace

    from seapkm.report import tracking_card

    model = torso_model()
    seapkm.solve(model, torso_point_to_point()).to_csv(os.path.join(folder, "results.csv"))
    # an extra card of interactive plots like the demo's controller comparison: two runs on their
    # own times, one ending early, one with exact zeros (left out on the log axis)
    t = np.linspace(0, 1.5, 151)
    runs = {"run A": SimpleNamespace(t=t, pos_err=1e-3 * np.exp(-3 * t), rot_err=np.where(t < 0.5, 0.0, 1e-12 + 0 * t)),
            "run B": SimpleNamespace(t=t[:80], pos_err=1e-5 * np.exp(5 * t[:80]), rot_err=1e-4 * (1 + t[:80]))}
    card = tracking_card(runs, "Controllers: tracking error", "two made-up runs", task=model.task)
    write_report(folder, read_results(os.path.join(folder, "results.csv"), model), model, png=False, cards=[card])
    return os.path.join(folder, "report.html")


@pytest.fixture(scope="module")
def browser():
    with playwright_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _open(browser, path, width=1400, height=900):
    context = browser.new_context(viewport={"width": width, "height": height})
    pg = context.new_page()
    pg.console_errors, pg.requests = [], []
    pg.on("console", lambda m: pg.console_errors.append(m.text) if m.type == "error" else None)
    pg.on("pageerror", lambda e: pg.console_errors.append(f"uncaught: {e}"))
    pg.on("request", lambda r: pg.requests.append(r.url))
    pg.goto("file://" + path)
    pg.wait_for_function("window.seapkmReport !== undefined", timeout=10_000)
    return pg


@pytest.fixture(scope="module")
def page(report_path, browser):
    pg = _open(browser, report_path)
    yield pg
    pg.context.close()


def _pixels(png: bytes) -> np.ndarray:
    import matplotlib.image as mpimg

    return mpimg.imread(io.BytesIO(png), format="png")[..., :3]


def _time_text(page) -> str:
    return page.inner_text("#time")


def test_page_loads_without_console_errors_or_requests(page, report_path):
    page.wait_for_timeout(500)
    assert page.console_errors == []
    # exactly the file itself: no script, style, font, image or fetch from anywhere
    assert [u for u in page.requests if not u.startswith("data:")] == ["file://" + report_path]


def test_scene_draws_something(page):
    img = _pixels(page.locator("#scene").screenshot())
    # a blank canvas (or only the background gradient) has a tiny spread; legs and platform add
    # bright and coloured pixels: demand a spread of 0.05 and over 2 % pixels far from the background
    assert img.std() > 0.05
    background = np.median(img.reshape(-1, 3), axis=0)
    far = np.linalg.norm(img - background, axis=-1) > 0.25
    assert far.mean() > 0.02


def test_every_plot_draws(page):
    canvases = page.locator("#plots canvas[data-plot]")
    n = canvases.count()
    assert n >= 10
    # one screenshot of the plot grid, cut into the canvases (CSS pixels = device pixels here)
    grid = page.locator("#plots")
    img = _pixels(grid.screenshot())
    origin = grid.bounding_box()  # after the screenshot, which may have scrolled the page
    assert abs(img.shape[0] - origin["height"]) <= 2
    for k in range(n):
        b = canvases.nth(k).bounding_box()
        x0, y0 = int(b["x"] - origin["x"]), int(b["y"] - origin["y"])
        part = img[y0:y0 + int(b["height"]), x0:x0 + int(b["width"])]
        assert part.size > 0 and part.std() > 0.02, k


def test_extra_card_plots_draw(page):
    # the card sits between the trajectory plots and the details, its plots drawn (not blank)
    card = page.locator("section.plots-card", has_text="Controllers: tracking error")
    assert card.count() == 1
    canvases = card.locator("canvas[data-plot]")
    assert canvases.count() == 2
    for k in range(2):
        img = _pixels(canvases.nth(k).screenshot())
        assert img.std() > 0.02, k
    assert page.console_errors == []


def test_animation_advances_when_played_and_holds_when_paused(page):
    button = page.locator("#play")
    if button.inner_text().strip() == "Pause":  # it starts playing on load
        button.click()
    assert button.inner_text().strip() == "Play"
    page.evaluate("window.seapkmReport.seek(0.5)")
    t_paused = _time_text(page)
    scene_paused = _pixels(page.locator("#scene").screenshot())
    page.wait_for_timeout(600)
    assert _time_text(page) == t_paused
    button.click()
    page.wait_for_timeout(1200)
    t_played = _time_text(page)
    scene_played = _pixels(page.locator("#scene").screenshot())
    button.click()
    assert t_played != t_paused
    assert float(t_played.split()[2]) > float(t_paused.split()[2])
    # the legs moved and changed colour: some pixels differ clearly
    assert (np.abs(scene_played - scene_paused).max(axis=-1) > 0.1).mean() > 0.002
    assert page.console_errors == []


def test_slider_scrubs_to_the_chosen_frame(page):
    n_frames = int(page.get_attribute("#scrub", "max")) + 1
    duration = float(_time_text(page).split()[5])
    assert abs(n_frames - (30 * duration + 1)) <= 1  # 30 frames per second of motion
    if page.locator("#play").inner_text().strip() == "Pause":
        page.locator("#play").click()
    page.evaluate("""(k) => { const s = document.getElementById('scrub'); s.value = String(k);
                      s.dispatchEvent(new Event('input')); }""", n_frames // 2)
    t_mid = float(_time_text(page).split()[2])
    t_end = float(_time_text(page).split()[5])
    assert abs(t_mid - t_end / 2) < 0.1
    assert page.locator("#play").inner_text().strip() == "Play"


# ----------------------------------------------------------------------------------------------
# every example model (issue 9): the 3D view draws any limb as its chain of joint points

from test_report import EXAMPLE_IDS, EXAMPLES, example_paths, mixed_planar_spec, short_trajectory  # noqa: E402


@pytest.fixture(scope="module", params=EXAMPLES + [("mixed", None)], ids=EXAMPLE_IDS + ["mixed"])
def example_page(request, browser, tmp_path_factory):
    name = request.param[0]
    folder = tmp_path_factory.mktemp(f"browser_{name}")
    if name == "mixed":
        model = seapkm.model_from_dict(mixed_planar_spec())
        traj_path = example_paths("planar_3rrr", "planar_3rrr_circle")[1]
    else:
        model_path, traj_path = example_paths(*request.param)
        model = seapkm.load_model(model_path)
    traj = seapkm.load_trajectory(short_trajectory(traj_path, folder, rate=100))
    seapkm.solve(model, traj).to_csv(str(folder / "results.csv"))
    write_report(str(folder), read_results(str(folder / "results.csv"), model), model, png=False)
    pg = _open(browser, str(folder / "report.html"), 1440, 900)
    pg.evaluate("""() => { const r = window.seapkmReport; r.play(false);
        const t = JSON.parse(document.getElementById('report-data').textContent).anim.t;
        r.seek(t[Math.floor(t.length / 4)]); }""")
    yield name, model, pg
    pg.context.close()


def _hex_rgb(color):
    return np.array([int(color[k:k + 2], 16) for k in (1, 3, 5)]) / 255.0


def test_example_report_draws_every_limb_in_its_colour(example_page):
    from seapkm.report import limb_colors

    name, model, pg = example_page
    assert pg.console_errors == []
    png = pg.locator("#scene").screenshot()
    if os.environ.get("SEAPKM_SCREENSHOTS"):
        os.makedirs(os.environ["SEAPKM_SCREENSHOTS"], exist_ok=True)
        with open(os.path.join(os.environ["SEAPKM_SCREENSHOTS"], f"scene_{name}.png"), "wb") as f:
            f.write(png)
    img = _pixels(png)
    img = img[:, : img.shape[1] - 170]  # without the colour bars at the right
    background = np.median(img.reshape(-1, 3), axis=0)
    assert (np.linalg.norm(img - background, axis=-1) > 0.25).mean() > 0.01
    # each limb's identity colour covers a visible stretch of the picture (its segments and dots)
    colors = limb_colors(model)
    assert len(colors) == model.n_limbs
    for l, color in enumerate(colors):
        near = np.linalg.norm(img - _hex_rgb(color), axis=-1) < 0.04
        assert near.sum() > 150, (model.limb_names[l], color, int(near.sum()))


def test_example_report_view_and_plots(example_page):
    name, model, pg = example_page
    view = pg.evaluate("[window.seapkmReport.view, window.seapkmReport.camera.el]")
    if model.is_planar:
        assert view[0] == "top" and abs(view[1] - np.pi / 2) < 1e-12  # from above, the xy plane
    else:
        assert view[0] == "3d" and view[1] < 1.0
    # one live force bar per actuator, every plot drawn (not blank)
    assert pg.locator("#live .live-row").count() == model.n_actuators
    canvases = pg.locator("#plots canvas[data-plot]")
    assert canvases.count() >= 9
    grid = pg.locator("#plots")
    img = _pixels(grid.screenshot())
    origin = grid.bounding_box()
    for k in range(canvases.count()):
        b = canvases.nth(k).bounding_box()
        x0, y0 = int(b["x"] - origin["x"]), int(b["y"] - origin["y"])
        part = img[y0:y0 + int(b["height"]), x0:x0 + int(b["width"])]
        assert part.size > 0 and part.std() > 0.02, k
    assert pg.locator("#per-actuator tr").count() == 1 + model.n_actuators
    # the model's actuator parameters, each with its unit per joint type
    params = pg.inner_text("#model-actuators")
    assert pg.locator("#model-actuators tr").count() == 1 + model.n_actuators
    for kind, unit in (("prismatic", "N/m"), ("revolute", "N m/rad")):
        assert (unit in params) == (kind in model.actuated_types), (kind, params)
    # the 3D view's texts (limb names, colour bars: two for the mixed model) apart
    assert _overlaps(pg.evaluate("window.seapkmReport.labels()"), tol=0.0) == []
    assert pg.console_errors == []


def test_simulation_report_draws_the_simulated_mechanism(browser, tmp_path):
    # the report of a `seapkm simulate` folder (tracking.csv + model.yaml) uses the same page
    from seapkm.report import limb_colors, read_tracking, write_simulation_report
    from seapkm.simulate import simulate

    model_path, traj_path = example_paths("five_bar", "five_bar_circle")
    model = seapkm.load_model(model_path)
    sim = simulate(model, seapkm.load_trajectory(traj_path), "flatness", duration=0.3, rate=100,
                   offset=[0.002, 0.0])
    sim.to_csv(str(tmp_path / "tracking.csv"))
    path = write_simulation_report(str(tmp_path), read_tracking(str(tmp_path / "tracking.csv"), model), model)[0]
    pg = _open(browser, path)
    try:
        pg.evaluate("window.seapkmReport.play(false)")
        img = _pixels(pg.locator("#scene").screenshot())[:, :-170]
        for color in limb_colors(model):
            assert (np.linalg.norm(img - _hex_rgb(color), axis=-1) < 0.04).sum() > 150, color
        assert pg.locator("canvas[data-plot]").count() >= 6
        assert pg.console_errors == []
    finally:
        pg.context.close()


# ----------------------------------------------------------------------------------------------
# layout at a narrow (800 px) and a wide viewport (issue 14.4), the torso and the planar 3-RRR
# report with the controller comparison (issue 10.4): no horizontal scrollbar, no text label over
# another (in the 3D view, the legends, the plot keys, the tiles and tables), the mechanism filling
# its panel

LAYOUT_WIDTHS = (800, 1400)
# the drawn mechanism (its limbs' colours in the screenshot) spans at least this fraction of the
# 3D panel along the panel's limiting direction (measured: torso 0.75, planar 0.78 at both
# widths; 0.66 and 0.76 before the fit left room for the texts only)
MIN_FILL = 0.6
# containers whose texts must not overlap each other
TEXT_CONTAINERS = ("#chips", ".card-head", "#legend", ".plots-card .legend", ".plot h3", "#tiles", "#live",
                   ".controls", "table.summary")

_TEXT_BOXES_JS = """(sel) => Array.from(document.querySelectorAll(sel)).map((c) => {
    const out = [], walk = document.createTreeWalker(c, NodeFilter.SHOW_TEXT);
    let n, k = 0;
    while ((n = walk.nextNode())) {
        if (!n.textContent.trim()) continue;
        const r = document.createRange(); r.selectNodeContents(n);
        for (const b of r.getClientRects()) if (b.width > 0 && b.height > 0)
            out.push({node: k, text: n.textContent.trim().slice(0, 40),
                      x0: b.left, y0: b.top, x1: b.right, y1: b.bottom});
        k++;
    }
    return out; })"""


def _overlaps(boxes, tol=0.5):
    """Pairs of boxes (of different texts) that overlap by more than tol px both ways; base
    anchors (of the 3D view) may overlap each other, not a text."""
    bad = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            if a.get("node", i) == b.get("node", -1) or a.get("kind") == b.get("kind") == "anchor":
                continue
            dx = min(a["x1"], b["x1"]) - max(a["x0"], b["x0"])
            dy = min(a["y1"], b["y1"]) - max(a["y0"], b["y0"])
            if dx > tol and dy > tol:
                bad.append((a["text"], b["text"]))
    return bad


@pytest.fixture(scope="module")
def planar_comparison_path(tmp_path_factory):
    from test_report import planar_comparison_report

    return planar_comparison_report(tmp_path_factory.mktemp("browser_comparison"))


@pytest.fixture(scope="module", params=[(r, w) for r in ("torso", "planar") for w in LAYOUT_WIDTHS],
                ids=[f"{r}-{w}px" for r in ("torso", "planar") for w in LAYOUT_WIDTHS])
def layout_page(request, browser, report_path, planar_comparison_path):
    name, width = request.param
    if name == "torso":
        model, path = torso_model(), report_path
    else:
        model, _, path = planar_comparison_path
    pg = _open(browser, path, width, 900)
    pg.evaluate("""() => { const r = window.seapkmReport; r.play(false);
        const t = JSON.parse(document.getElementById('report-data').textContent).anim.t;
        r.seek(t[Math.floor(t.length / 4)]); }""")
    yield name, width, model, pg
    pg.context.close()


def test_layout_has_no_horizontal_scrollbar(layout_page):
    _, width, _, pg = layout_page
    sw, cw = pg.evaluate("[document.documentElement.scrollWidth, document.documentElement.clientWidth]")
    assert sw <= cw == width, (sw, cw)
    assert pg.console_errors == []


def test_layout_texts_do_not_overlap(layout_page):
    _, width, _, pg = layout_page
    for sel in TEXT_CONTAINERS:
        for k, boxes in enumerate(pg.evaluate(_TEXT_BOXES_JS, sel)):
            assert _overlaps(boxes) == [], (width, sel, k, _overlaps(boxes)[:3])
    # the texts drawn in the 3D view: header, colour bars, limb names; inside the canvas, apart
    # from each other and from the base anchors (their dots and rings)
    labels = pg.evaluate("window.seapkmReport.labels()")
    b = pg.locator("#scene").bounding_box()
    names = [lb for lb in labels if lb["kind"] == "limb"]
    assert len(names) == pg.evaluate("JSON.parse(document.getElementById('report-data').textContent).limbs.length")
    for lb in labels:
        if lb["kind"] == "anchor":
            continue
        assert lb["x0"] >= 0 and lb["y0"] >= 0 and lb["x1"] <= b["width"] and lb["y1"] <= b["height"], lb
    assert _overlaps(labels, tol=0.0) == []
    # when played the labels stay apart in every frame drawn
    for k in range(1, 6):
        pg.evaluate(f"""() => {{ const t = JSON.parse(document.getElementById('report-data').textContent).anim.t;
            window.seapkmReport.seek(t[Math.floor((t.length - 1) * {k} / 5)]); }}""")
        assert _overlaps(pg.evaluate("window.seapkmReport.labels()"), tol=0.0) == [], k


def test_layout_mechanism_fills_its_panel(layout_page):
    from seapkm.report import limb_colors

    name, width, model, pg = layout_page
    img = _pixels(pg.locator("#scene").screenshot())
    H, W = img.shape[:2]
    near = np.zeros((H, W), bool)
    for color in limb_colors(model):
        near |= np.linalg.norm(img - _hex_rgb(color), axis=-1) < 0.06
    ys, xs = np.nonzero(near)
    fill = max((xs.max() - xs.min()) / W, (ys.max() - ys.min()) / H)
    if os.environ.get("SEAPKM_SCREENSHOTS"):
        print(f"{name} at {width} px: mechanism fills {fill:.2f} of the {W} x {H} panel")
    assert fill >= MIN_FILL, (name, width, fill)
    # the panel itself is most of the card's width on a narrow screen
    card = pg.locator(".viewer").bounding_box()
    assert W >= 0.9 * card["width"] - 40


def test_layout_comparison_section_renders(layout_page):
    # the planar report's controller comparison: legend, plots, the table of the eight runs fitting
    # the card (the torso report's made-up card has plots and legend only)
    name, width, model, pg = layout_page
    card = pg.locator("section.plots-card", has_text="Controllers: tracking error")
    assert card.count() == 1
    runs = 8 if name == "planar" else 2
    assert card.locator(".legend .item").count() == runs
    for k in range(card.locator("canvas[data-plot]").count()):
        assert _pixels(card.locator("canvas[data-plot]").nth(k).screenshot()).std() > 0.02, k
    if name == "planar":
        assert card.locator("table.runs tr").count() == 1 + runs
        text = card.locator("table.runs").inner_text()
        for head in ("peak error (m)", "late error (m)", "decay rate σ (1/s)", "peak |τ| (N m)"):
            assert head in text, head
        wrap = card.locator(".table-wrap")  # the table fits the card (no scrolling inside it)
        sw, cw = wrap.evaluate("(e) => [e.scrollWidth, e.clientWidth]")
        assert sw <= cw + 1, (width, sw, cw)
    else:
        assert card.locator("table.runs").count() == 0
    assert pg.console_errors == []
