"""The viser viewer's page as a test sees it (the browser tests' shared helpers): the frame in its
HUD, its Frame slider, and its canvas as an image."""

from __future__ import annotations

import re
import time

import cv2
import numpy as np

HUD_FRAME = re.compile(r"frame (\d+) / (\d+)")
SCENE = "canvas[data-engine]"  # viser's three.js canvas (the page has other, empty canvases)


def frame_in_hud(page) -> int | None:
    m = HUD_FRAME.search(page.inner_text("body"))
    return int(m.group(1)) if m else None


def wait_for_frame(page, predicate, timeout: float = 20.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        f = frame_in_hud(page)
        if f is not None and predicate(f):
            return f
        time.sleep(0.1)
    raise AssertionError(f"the viewer's frame stayed at {frame_in_hud(page)}")


def set_frame(page, frame: int) -> None:
    """Type into the number box of viser's "Frame" slider (what a user does to jump)."""
    box = page.locator("label", has_text=re.compile(r"^Frame$")).locator(
        "xpath=ancestor::*[.//input[@type='text']][1]").locator("input[type=text]").first
    box.fill(str(frame))
    box.press("Enter")


def canvas_image(page) -> np.ndarray:
    img = cv2.imdecode(np.frombuffer(page.locator(SCENE).screenshot(), np.uint8), cv2.IMREAD_COLOR)
    return img.astype(np.int16)


def settle(page, seconds: float = 2.0) -> None:
    """Software WebGL draws slowly: give it time after the last change."""
    page.wait_for_timeout(int(seconds * 1000))


def grass_fraction(img: np.ndarray) -> float:
    b, g, r = img[..., 0], img[..., 1], img[..., 2]
    return float(((g > r + 25) & (g > b + 25)).mean())


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    return float((np.abs(a - b).max(axis=2) > 30).mean())
