"""Drives pathlab's dashboard in headless Chromium through chromedriver (Selenium),
as a user would: submit an experiment with the form, watch its progress bar reach
done over server-sent events, read its page, filter the run table, and cancel a
second, running experiment from the index. Saves a screenshot after each step.

Usage: dashboard_clicks.py BASE_URL TOKEN SCREENSHOT_DIR
Prints one JSON line of what it saw; exits non-zero (with the reason) on failure.
tests/browser.rs runs it against a server it started.
"""

import json
import os
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support import expected_conditions as EC
from selenium.webdriver.support.ui import WebDriverWait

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


def check(box, on):
    if box.is_selected() != on:
        box.click()


try:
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

    # 3. The run table and its filter.
    filt = driver.find_element(By.ID, "run-filter")
    count = driver.find_element(By.ID, "run-count")
    seen["runs_before"] = count.text
    filt.send_keys("fringe")
    wait.until(lambda d: count.text != seen["runs_before"])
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
