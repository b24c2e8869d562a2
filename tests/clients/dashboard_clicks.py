"""Drives pathlab's dashboard in headless Chromium through chromedriver (Selenium),
as a user would: submit an experiment with the form, watch its progress bar reach
done over server-sent events, read its page, filter the run table, and cancel a
second, running experiment from the index, and filter the run table of a
thousand-run experiment (the filter asks the server; later pages load as the
table's end scrolls into view). Saves a screenshot after each step.

Usage: dashboard_clicks.py BASE_URL TOKEN SCREENSHOT_DIR
Prints one JSON line of what it saw; exits non-zero (with the reason) on failure.
tests/it/browser.rs runs it against a server it started.
"""

import json
import os
import sys
import time
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support import expected_conditions as EC
from selenium.webdriver.support.ui import Select, WebDriverWait

base, token, shots = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(shots, exist_ok=True)

options = webdriver.ChromeOptions()
options.binary_location = os.environ.get("CHROMIUM", "/usr/bin/chromium")
for flag in [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--window-size=1400,2400",
    "--user-data-dir=" + os.path.join(shots, "profile"),
]:
    options.add_argument(flag)
service = Service(os.environ.get("CHROMEDRIVER", "/usr/bin/chromedriver"))
driver = webdriver.Chrome(options=options, service=service)
wait = WebDriverWait(driver, 120)
seen = {}
step = [0]


def shot(name):
    step[0] += 1
    driver.save_screenshot(os.path.join(shots, f"{step[0]:02d}-{name}.png"))


def api(path, body=None):
    request = urllib.request.Request(
        base + path,
        data=None if body is None else json.dumps(body).encode(),
        headers={"Content-Type": "application/json", "Authorization": "Bearer " + token},
    )
    with urllib.request.urlopen(request, timeout=60) as r:
        return json.loads(r.read())


def settled(d):
    """Whether the run table has no request of its own in flight."""
    return d.find_element(By.ID, "run-query").get_attribute("data-loading") is None


def check(box, on):
    if box.is_selected() != on:
        box.click()


try:
    # The thousand-run experiment of step 5 runs while the others are clicked.
    big = api("/v1/experiments", {"worlds": ["easy"], "planners": ["astar", "fringe"],
                                   "runs": 500, "seed": 3})["id"]
    seen["big"] = big

    # 1. The index and its form: one world, two grid planners, 2 runs, seed 7.
    driver.get(base + "/")
    form = wait.until(EC.presence_of_element_located((By.ID, "submit-form")))
    for box in form.find_elements(By.CSS_SELECTOR, "input[name=worlds]"):
        check(box, box.get_attribute("value") == "easy")
    for box in form.find_elements(By.CSS_SELECTOR, "input[name=planners]"):
        check(box, box.get_attribute("value") in ("astar", "fringe"))
    for name, value in [("runs", "2"), ("seed", "7"), ("token", token)]:
        field = form.find_element(By.NAME, name)
        field.clear()
        field.send_keys(value)
    # The token is kept on change; leave the field so that it fires.
    form.find_element(By.NAME, "runs").click()
    shot("form-filled")
    form.find_element(By.CSS_SELECTOR, "button[type=submit]").click()

    # 2. The experiment's page: its progress bar follows the runs over SSE, then
    # the page reloads with the report.
    wait.until(EC.url_contains("/experiments/"))
    first = driver.current_url.rsplit("/", 1)[1]
    seen["submitted"] = first
    shot("submitted")
    wait.until(EC.text_to_be_present_in_element((By.CSS_SELECTOR, "[data-watch] .status"), "done"))
    wait.until(EC.presence_of_element_located((By.ID, "runs")))
    bar = driver.find_element(By.CSS_SELECTOR, "[data-watch] progress")
    seen["progress"] = [bar.get_attribute("value"), bar.get_attribute("max")]
    seen["count"] = driver.find_element(By.CSS_SELECTOR, "[data-watch] .count").text
    shot("done")

    # 2b. What the first screen of a laptop (1400 x 900) shows of the report:
    # where the first world's figures and its first table sit on the page, and
    # whether the paths plot (lazy) was loaded without scrolling.
    driver.set_window_size(1400, 900)
    driver.execute_script("window.scrollTo(0, 0)")
    wait.until(lambda d: d.execute_script(
        "const i = document.querySelector('section.world figure img');"
        "return i !== null && i.complete && i.naturalWidth > 0;"))
    seen["first_screen"] = driver.execute_script("""
        const top = e => e.getBoundingClientRect().top + window.scrollY;
        const world = document.querySelector('section.world');
        return {
            screen: window.innerHeight,
            figures: [...world.querySelectorAll('figure')].map(f => [
                f.querySelector('figcaption').textContent, top(f)]),
            first_table: top(world.querySelector('table')),
        };""")
    shot("first-screen")
    driver.set_window_size(1400, 2400)

    # 3. The run table and its filter.
    count = driver.find_element(By.ID, "run-count")
    wait.until(lambda d: count.text != "")
    seen["runs_before"] = count.text
    Select(driver.find_element(By.NAME, "planner")).select_by_value("fringe")
    wait.until(settled)
    seen["runs_filtered"] = count.text
    visible = [r for r in driver.find_elements(By.CSS_SELECTOR, "#runs tbody tr") if r.is_displayed()]
    seen["visible_planners"] = sorted({r.text.split()[1] for r in visible})
    shot("filtered")

    # 4. A second, long experiment submitted with the form, cancelled from the index.
    driver.get(base + "/")
    form = wait.until(EC.presence_of_element_located((By.ID, "submit-form")))
    for box in form.find_elements(By.CSS_SELECTOR, "input[name=worlds]"):
        check(box, box.get_attribute("value") == "hard")
    for box in form.find_elements(By.CSS_SELECTOR, "input[name=planners]"):
        check(box, box.get_attribute("value") == "psod")
    runs = form.find_element(By.NAME, "runs")
    runs.clear()
    runs.send_keys("200")
    form.find_element(By.CSS_SELECTOR, "button[type=submit]").click()
    wait.until(EC.url_contains("/experiments/"))
    second = driver.current_url.rsplit("/", 1)[1]
    seen["second"] = second
    driver.get(base + "/")
    button = wait.until(
        EC.element_to_be_clickable((By.CSS_SELECTOR, f"button[data-cancel='{second}']"))
    )
    shot("before-cancel")
    button.click()
    # The page reloads; the row shows the experiment cancelled and no button.
    row_status = (By.CSS_SELECTOR, f"[data-watch='{second}'] .status")
    wait.until(EC.text_to_be_present_in_element(row_status, "cancelled"))
    seen["second_status"] = driver.find_element(*row_status).text
    seen["cancel_buttons_left"] = len(
        driver.find_elements(By.CSS_SELECTOR, f"button[data-cancel='{second}']")
    )
    shot("cancelled")

    # 5. The thousand-run experiment's page: its first page of runs, a filter
    # the server answers for every run, then the next page as the end of the
    # table scrolls into view.
    deadline = time.monotonic() + 900
    while api(f"/v1/experiments/{big}")["status"] != "done":
        if time.monotonic() > deadline:
            raise RuntimeError("the thousand-run experiment did not finish")
        time.sleep(1)
    driver.get(base + "/experiments/" + big)
    count = wait.until(EC.presence_of_element_located((By.ID, "run-count")))
    wait.until(lambda d: count.text != "")
    rows = lambda: driver.find_elements(By.CSS_SELECTOR, "#runs tbody tr")
    seen["big_before"] = count.text
    seen["big_rows_before"] = len(rows())
    Select(driver.find_element(By.NAME, "planner")).select_by_value("fringe")
    Select(driver.find_element(By.NAME, "outcome")).select_by_value("reached")
    wait.until(settled)
    seen["big_filtered"] = count.text
    seen["big_planners"] = sorted({r.text.split()[1] for r in rows()})
    seen["big_outcomes"] = sorted({r.text.split()[3] for r in rows()})
    first_page = len(rows())
    more = driver.find_element(By.ID, "runs-more")
    driver.execute_script("arguments[0].scrollIntoView()", more)
    wait.until(lambda d: len(rows()) > first_page and settled(d))
    seen["big_rows_after_scroll"] = len(rows())
    seen["big_count_after_scroll"] = count.text
    shot("big-filtered")
    print(json.dumps(seen))
except Exception as e:  # report what was seen so far, and where it stopped
    try:
        shot("failure")
    except Exception:
        pass
    print(json.dumps({"error": repr(e), "seen": seen, "url": driver.current_url}))
    sys.exit(1)
finally:
    driver.quit()
