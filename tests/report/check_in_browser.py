"""Opens chaostrack's HTML pages in headless Chromium (Debian's chromium and
chromium-driver, driven by Debian's python3-selenium) and checks what a person
opening them would see:
  - each page loads from file:// with no console error and no failed load;
  - on a run's report.html the <video> reaches loadedmetadata with the
    expected duration (so the H.264 file plays in a browser);
  - every <img> decoded (naturalWidth > 0) and every local link exists;
  - a screenshot of the page is not blank (many distinct colours).

usage: check_in_browser.py PAGE.html [--video-seconds S] [PAGE.html ...]
Exit 0 when every check passes, 1 otherwise (each failure on one line).
"""
import argparse
import io
import os
import sys
import urllib.parse

from PIL import Image
from selenium import webdriver
from selenium.webdriver.chrome.service import Service


def browser():
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1400,1000", "--autoplay-policy=no-user-gesture-required",
                "--allow-file-access-from-files"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


WAIT_FOR_VIDEO = """
const done = arguments[arguments.length - 1];
const v = document.querySelector('video');
if (!v) { done({present: false}); return; }
function report(kind) {
  done({present: true, kind: kind, duration: v.duration, width: v.videoWidth,
        height: v.videoHeight, error: v.error ? v.error.code : null});
}
if (v.readyState >= 1) { report('ready'); return; }
v.addEventListener('loadedmetadata', () => report('loadedmetadata'));
v.addEventListener('error', () => report('error'));
v.load();
"""


def check_page(driver, path, video_seconds, failures):
    url = "file://" + urllib.parse.quote(os.path.abspath(path))
    driver.get(url)
    state = driver.execute_script("return document.readyState")
    if state != "complete":
        failures.append(f"{path}: document.readyState is {state}")
    video = driver.execute_async_script(WAIT_FOR_VIDEO)
    if video_seconds is not None:
        if not video["present"]:
            failures.append(f"{path}: no <video> element")
        elif video["kind"] == "error":
            failures.append(f"{path}: the video does not play (MediaError {video['error']})")
        elif abs(video["duration"] - video_seconds) > 0.1:
            failures.append(f"{path}: video duration {video['duration']:.3f} s, expected "
                            f"{video_seconds:.3f} s")
        else:
            print(f"{path}: video plays: {video['duration']:.3f} s, "
                  f"{video['width']}x{video['height']}")
    images = driver.execute_script(
        "return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, "
        "i.naturalWidth]);")
    for src, complete, width in images:
        driver.execute_script("arguments[0].scrollIntoView()",
                              driver.find_element("css selector", f"img[src='{src}']"))
    images = driver.execute_script(
        "return Array.from(document.images).map(i => [i.getAttribute('src'), i.naturalWidth]);")
    for src, width in images:
        if width == 0:
            failures.append(f"{path}: image {src} did not load")
    base = os.path.dirname(os.path.abspath(path))
    for href in driver.execute_script(
            "return Array.from(document.links).map(a => a.getAttribute('href'));"):
        if "://" not in href and not href.startswith("#"):
            if not os.path.exists(os.path.join(base, urllib.parse.unquote(href))):
                failures.append(f"{path}: link {href} leads nowhere")
    for entry in driver.get_log("browser"):
        if entry["level"] in ("SEVERE", "ERROR"):
            failures.append(f"{path}: console: {entry['message']}")
    driver.execute_script("window.scrollTo(0, 0)")
    shot = Image.open(io.BytesIO(driver.get_screenshot_as_png())).convert("RGB")
    colours = len(shot.getcolors(maxcolors=1 << 20) or [])
    if colours < 16:
        failures.append(f"{path}: the screenshot is blank ({colours} colours)")
    print(f"{path}: {len(images)} images, screenshot {shot.size[0]}x{shot.size[1]} with "
          f"{colours} colours")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("pages", nargs="+")
    parser.add_argument("--video-seconds", type=float, action="append", default=[],
                        help="expected duration of the video of each page, in order")
    args = parser.parse_intermixed_args()
    failures = []
    driver = browser()
    try:
        for i, page in enumerate(args.pages):
            seconds = args.video_seconds[i] if i < len(args.video_seconds) else None
            check_page(driver, page, seconds, failures)
    finally:
        driver.quit()
    for f in failures:
        print("FAIL", f)
    print(f"browser check: {len(args.pages)} page(s), {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
