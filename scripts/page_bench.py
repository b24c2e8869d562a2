#!/usr/bin/env python3
"""Page benchmark (issue 25): how long a person waits for an experiment's page.

Starts one release server per binary given (SQLite in a temp dir), runs three
experiments of about 100, 1,000 and 10,000 runs (A* and Fringe on `easy`),
then opens each experiment's dashboard page in headless Chromium (Debian's,
through chromedriver and Selenium) --repeat times, the browser started once
beforehand, and reads the page's own Navigation Timing: from navigation start
to the load event's end, and to the first contentful paint. Each page is
opened once before measuring, so the server's report cache is warm, as it is
for anyone but the first visitor. Prints one JSON report: per binary and size,
the median and all samples (ms), and the page's size in bytes.

Usage:
  cargo build --release
  scripts/page_bench.py [--binary target/release/pathlab ...] [--repeat 5]

Give --binary twice (an older build first) to measure both in one run.
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import threading
import time
import urllib.request

from selenium import webdriver
from selenium.webdriver.chrome.service import Service

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# (runs per planner): 2 planners x 1 world x n.
SIZES = {"100": 50, "1000": 500, "10000": 5000}


def http(base, method, path, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=600) as r:
        return r.read()


def start_server(binary, db):
    proc = subprocess.Popen(
        [binary, "serve", "--db", db, "--http", "127.0.0.1:0", "--grpc", "127.0.0.1:0",
         "--workers", "2"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for line in proc.stdout:
        if "listening" in line:
            m = re.search(r"http\S*?(127\.0\.0\.1:\d+)", line)
            # Keep reading its log, so that a full pipe never blocks it.
            threading.Thread(target=lambda: [None for _ in proc.stdout], daemon=True).start()
            return proc, "http://" + m.group(1)
    raise RuntimeError("the server did not start")


def browser(profile):
    options = webdriver.ChromeOptions()
    options.binary_location = os.environ.get("CHROMIUM", "/usr/bin/chromium")
    for flag in ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--window-size=1400,1000",
                 "--user-data-dir=" + profile]:
        options.add_argument(flag)
    service = Service(os.environ.get("CHROMEDRIVER", "/usr/bin/chromedriver"))
    return webdriver.Chrome(options=options, service=service)


TIMING = """
const nav = performance.getEntriesByType("navigation")[0];
const paint = performance.getEntriesByName("first-contentful-paint")[0];
return [nav.loadEventEnd - nav.startTime, paint ? paint.startTime : null];
"""


def measure(binary, repeat, tmp):
    db = os.path.join(tmp, os.path.basename(binary) + "-%d.db" % time.time_ns())
    proc, base = start_server(binary, db)
    try:
        ids = {}
        for size, n in SIZES.items():
            body = {"worlds": ["easy"], "planners": ["astar", "fringe"], "runs": n, "seed": 1}
            ids[size] = json.loads(http(base, "POST", "/v1/experiments", body))["id"]
        for eid in ids.values():
            while json.loads(http(base, "GET", f"/v1/experiments/{eid}"))["status"] != "done":
                time.sleep(1)
        driver = browser(os.path.join(tmp, "profile-%d" % time.time_ns()))
        out = {}
        try:
            for size, eid in ids.items():
                url = f"{base}/experiments/{eid}"
                page_bytes = len(http(base, "GET", f"/experiments/{eid}"))
                driver.get(url)  # warms the server's report cache
                loads, paints = [], []
                for _ in range(repeat):
                    driver.get("about:blank")
                    driver.get(url)
                    load, paint = driver.execute_script(TIMING)
                    loads.append(round(load, 1))
                    paints.append(None if paint is None else round(paint, 1))
                out[size] = {
                    "load_ms_median": statistics.median(loads),
                    "first_paint_ms_median": statistics.median(p for p in paints if p is not None),
                    "load_ms": loads,
                    "page_bytes": page_bytes,
                }
        finally:
            driver.quit()
        return out
    finally:
        proc.terminate()
        proc.wait(timeout=60)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--binary", action="append")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    binaries = args.binary or [os.path.join(ROOT, "target/release/pathlab")]
    tmp = tempfile.mkdtemp(prefix="pathlab-page-bench-")
    try:
        report = {"machine": f"{os.cpu_count()} cores",
                  "results": {b: measure(b, args.repeat, tmp) for b in binaries}}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
