"""The page in a real browser: headless Chromium from the system's packages, driven by selenium."""

import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

# an optional extra (asmm[urdf]/asmm[live]/bvhio), in the test extra that .ci/run installs: skipped only where it was not installed
pytest.importorskip("viser")

from asmm.character.body import Character  # noqa: E402
from asmm.render.shading import COLOURS  # noqa: E402

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
DRIVER = shutil.which("chromedriver")
#: Set to a folder to keep the screenshot (docs/live.png is made this way).
KEEP = os.environ.get("ASMM_LIVE_SCREENSHOT_DIR")


def body_share(image: np.ndarray) -> float:
    """Share of the pixels of the middle of ``image`` (H, W, 3) with the chromaticity of a body colour."""
    h, w = image.shape[:2]
    middle = image[int(0.3 * h):int(0.7 * h), int(0.4 * w):int(0.6 * w), :3].astype(float)
    total = middle.sum(axis=-1, keepdims=True)
    chroma = middle / np.maximum(total, 1.0)
    hits = np.zeros(middle.shape[:2], dtype=bool)
    for name in ("shirt", "trousers", "skin"):
        c = np.array(COLOURS[name]) / sum(COLOURS[name])
        hits |= (np.abs(chroma - c).max(axis=-1) < 0.03) & (total[..., 0] > 60)
    return float(hits.mean())


def screenshot(driver) -> np.ndarray:
    import io

    import imageio.v3 as iio

    return iio.imread(io.BytesIO(driver.get_screenshot_as_png()))


@pytest.fixture(scope="module")
def browser():
    if CHROMIUM is None or DRIVER is None:  # the one allowed skip: .ci/run installs Chromium where it can
        pytest.skip("no Chromium here (apt-get install chromium chromium-driver)")
    webdriver = pytest.importorskip("selenium.webdriver")  # selenium is in the test extra; skipped only without it
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1000,640",
                     "--use-angle=swiftshader", "--enable-unsafe-swiftshader"):
        options.add_argument(argument)
    driver = webdriver.Chrome(service=Service(DRIVER), options=options)
    yield driver
    driver.quit()


def test_two_tabs_show_the_same_character(browser, tmp_path):
    from asmm.live.server import LiveViewer

    with LiveViewer(Character(), port=0, out_dir=tmp_path) as viewer:
        viewer.start_controllers(None)
        viewer.move_target("right", [0.18, 0.33, 1.30])
        viewer.choose_shape("right", "point")
        browser.get(viewer.url)
        browser.switch_to.new_window("tab")
        browser.get(viewer.url)
        shares = []
        for handle in browser.window_handles:
            browser.switch_to.window(handle)
            started = time.perf_counter()
            while time.perf_counter() - started < 40:  # the scene arrives, swiftshader draws it
                image = screenshot(browser)
                if body_share(image) > 0.1:
                    break
                time.sleep(0.5)
            shares.append(body_share(image))
        assert len(viewer.server.get_clients()) == 2
        assert min(shares) > 0.1, shares
        if KEEP:
            import imageio.v3 as iio

            time.sleep(2.0)
            iio.imwrite(Path(KEEP) / "live.png", screenshot(browser)[..., :3])
