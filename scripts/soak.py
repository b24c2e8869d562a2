#!/usr/bin/env python3
"""Soak benchmark (issue 21): a mixed load against one release server.

For --seconds (default 600) it runs, side by side: experiment submissions, SSE
watchers, path queries with varied radii, a gRPC path session that reads its
answers and one that stops reading, /v1/paper with fresh seeds, /stats on a
finished experiment, and a /healthz probe every 100 ms. Then it waits for every
submitted experiment to finish and checks that each planned run was stored
exactly once. It prints one JSON report: per operation the count, throughput,
p50/p99 latency and status counts (429s included); /healthz p50/p99/max; the
server's resident memory after warm-up, each minute and at the end; the run
check.

Usage:
  cargo build --release
  scripts/soak.py [--seconds 600] [--db sqlite|postgres] [--binary target/release/pathlab]

--db postgres starts a throwaway cluster (initdb into a temp dir, a free port),
as the tests do. Needs python3 with grpcio and grpcio-reflection (what .ci/run
installs) for the sessions.
"""
import argparse
import base64
import glob
import json
import os
import random
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

import grpc
from google.protobuf import json_format, message_factory
from google.protobuf.descriptor_pool import DescriptorPool
from grpc_reflection.v1alpha.proto_reflection_descriptor_database import (
    ProtoReflectionDescriptorDatabase,
)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class Stats:
    """Latencies and statuses per operation, shared by the load threads."""

    def __init__(self):
        self.lock = threading.Lock()
        self.ops = {}

    def add(self, op, seconds, status):
        with self.lock:
            o = self.ops.setdefault(op, {"lat": [], "status": {}})
            o["lat"].append(seconds)
            o["status"][str(status)] = o["status"].get(str(status), 0) + 1

    def report(self, elapsed):
        out = {}
        with self.lock:
            for op, o in sorted(self.ops.items()):
                lat = sorted(o["lat"])
                out[op] = {
                    "count": len(lat),
                    "per_s": round(len(lat) / elapsed, 2),
                    "p50_ms": round(pct(lat, 50) * 1e3, 2),
                    "p99_ms": round(pct(lat, 99) * 1e3, 2),
                    "max_ms": round(lat[-1] * 1e3, 2) if lat else 0.0,
                    "status": o["status"],
                }
        return out


def pct(sorted_values, p):
    if not sorted_values:
        return 0.0
    k = min(len(sorted_values) - 1, int(round(p / 100 * (len(sorted_values) - 1))))
    return sorted_values[k]


def http(base, method, path, body=None, timeout=120):
    """(status, body bytes, seconds)."""
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method)
    if data is not None:
        req.add_header("content-type", "application/json")
    start = time.monotonic()
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, r.read(), time.monotonic() - start
    except urllib.error.HTTPError as e:
        return e.code, e.read(), time.monotonic() - start
    except (urllib.error.URLError, OSError) as e:
        return f"error:{type(e).__name__}", b"", time.monotonic() - start


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_postgres(tmp):
    """A throwaway cluster in tmp on a free port; its URL and the stop command."""
    found = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"))
    initdb = found[-1] if found else shutil.which("initdb")
    if not initdb:
        sys.exit("no initdb: install PostgreSQL's server binaries (apt package postgresql)")
    bindir = os.path.dirname(initdb)
    data = os.path.join(tmp, "pg")
    user = []
    if os.geteuid() == 0:
        # initdb refuses root: the cluster runs as the postgres user.
        subprocess.run(["chown", "postgres", tmp], check=True)
        user = ["runuser", "-u", "postgres", "--"]
    subprocess.run(user + [initdb, "-D", data, "-U", "postgres", "--auth=trust", "--locale=C",
                           "-E", "UTF8"], check=True, stdout=subprocess.DEVNULL)
    port = free_port()
    options = f"-p {port} -c listen_addresses=127.0.0.1 -k {tmp} -c max_connections=200"
    subprocess.run(user + [os.path.join(bindir, "pg_ctl"), "-D", data, "-l", os.path.join(tmp, "pg.log"),
                           "-w", "-o", options, "start"], check=True, stdout=subprocess.DEVNULL)
    stop = user + [os.path.join(bindir, "pg_ctl"), "-D", data, "-m", "fast", "stop"]
    return f"postgres://postgres@127.0.0.1:{port}/postgres", stop


def start_server(binary, db):
    p = subprocess.Popen([binary, "serve", "--http", "127.0.0.1:0", "--grpc", "127.0.0.1:0", "--db", db,
                          "--workers", "2", "--session-idle-seconds", "5"],
                         stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
    for line in p.stderr:
        m = re.search(r"http=(\S+) grpc=(\S+)", line)
        if m:
            threading.Thread(target=lambda: [None for _ in p.stderr], daemon=True).start()
            return p, "http://" + m.group(1), m.group(2)
    sys.exit("the server did not start")


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def office_map(w=400, h=300):
    """Walls around, a divider with a door, desks: pathlab's map JSON."""
    data = []
    for y in range(h):
        for x in range(w):
            wall = x < 2 or y < 2 or x >= w - 2 or y >= h - 2
            divider = w // 2 <= x < w // 2 + 2 and not (h // 2 <= y < h // 2 + 20)
            desk = 60 <= x < 100 and 80 <= y < 120
            data.append(100 if wall or divider or desk else 0)
    return {"name": "soak-office", "resolution": 0.05, "origin": [0.0, 0.0, 0.0],
            "width": w, "height": h, "data": data}


class Grpc:
    def __init__(self, target):
        self.channel = grpc.insecure_channel(target)
        self.pool = DescriptorPool(ProtoReflectionDescriptorDatabase(self.channel))
        m = self.pool.FindServiceByName("pathlab.v1.Paths").FindMethodByName("Session")
        self.req = message_factory.GetMessageClass(m.input_type)
        self.resp = message_factory.GetMessageClass(m.output_type)
        self.session = self.channel.stream_stream(
            "/pathlab.v1.Paths/Session",
            request_serializer=self.req.SerializeToString,
            response_deserializer=self.resp.FromString)

    def message(self, d):
        return json_format.ParseDict(d, self.req())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=600)
    ap.add_argument("--db", choices=["sqlite", "postgres"], default="sqlite")
    ap.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "pathlab"))
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="pathlab-soak-")
    stop_pg = None
    if args.db == "postgres":
        db, stop_pg = start_postgres(tmp)
    else:
        db = os.path.join(tmp, "soak.db")
    server, base, grpc_target = start_server(args.binary, db)
    stats = Stats()
    stop = threading.Event()
    submitted = []  # (id, planned)
    sub_lock = threading.Lock()
    status, body, _ = http(base, "POST", "/v1/maps", office_map())
    assert status in (200, 201), (status, body)

    def submitter():
        rng = random.Random(1)
        while not stop.is_set():
            spec = {"worlds": ["easy"], "planners": ["astar", "psofs"], "runs": 3,
                    "seed": rng.randrange(1 << 30)}
            status, body, s = http(base, "POST", "/v1/experiments", spec)
            stats.add("submit", s, status)
            if status == 202:
                with sub_lock:
                    submitted.append((json.loads(body)["id"], 6))
            stop.wait(2.0)

    def watcher(n):
        rng = random.Random(100 + n)
        while not stop.is_set():
            with sub_lock:
                pick = rng.choice(submitted)[0] if submitted else None
            if pick is None:
                stop.wait(0.5)
                continue
            status, _, s = http(base, "GET", f"/v1/experiments/{pick}/events", timeout=300)
            stats.add("sse_watch", s, status)

    def paths(n):
        rng = random.Random(200 + n)
        while not stop.is_set():
            q = {"map": "soak-office", "start": [0.5, 0.5], "goal": [19.0, 14.0],
                 "robot_radius": round(rng.uniform(0.05, 0.5), 6), "algorithm": "jps"}
            status, _, s = http(base, "POST", "/v1/paths", q)
            stats.add("path_query", s, status)

    def paper(n):
        # Two threads, each its own fresh seeds: one computes, the other is
        # refused while it does.
        seed = 1000 + n
        while not stop.is_set():
            seed += 2
            status, _, s = http(base, "GET", f"/v1/paper?runs=1&seed={seed}", timeout=300)
            stats.add("paper_fresh_seed", s, status)
            stop.wait(1.0)

    def stats_reader():
        while not stop.is_set():
            with sub_lock:
                first = submitted[0][0] if submitted else None
            if first is None:
                stop.wait(0.5)
                continue
            status, _, s = http(base, "GET", f"/v1/experiments/{first}/stats")
            stats.add("stats", s, status)
            stop.wait(0.2)

    def healthz():
        while not stop.is_set():
            status, _, s = http(base, "GET", "/healthz", timeout=10)
            stats.add("healthz", s, status)
            stop.wait(0.1)

    g = Grpc(grpc_target)
    open_msg = {"open": {"map": "soak-office", "start": {"x": 0.5, "y": 0.5},
                         "goal": {"x": 19.0, "y": 14.0}, "robot_radius": 0.2}}

    def session_reading():
        rng = random.Random(300)
        while not stop.is_set():
            msgs = [g.message(open_msg)]
            for _ in range(50):
                x, y = rng.randrange(100, 180), rng.randrange(100, 200)
                msgs.append(g.message({"update": {"cells": [{"x": x, "y": y, "value": 100}]}}))
                msgs.append(g.message({"update": {"cells": [{"x": x, "y": y, "value": 0}]}}))
            start = time.monotonic()
            try:
                answers = sum(1 for _ in g.session(iter(msgs), timeout=120))
                stats.add("session_101_messages", time.monotonic() - start, "ok" if answers == 101 else answers)
            except grpc.RpcError as e:
                stats.add("session_101_messages", time.monotonic() - start, e.code().name)

    def session_not_reading():
        while not stop.is_set():
            msgs = [g.message(open_msg)] + [g.message({"pose": {"x": 0.5 + 0.05 * (i % 2), "y": 0.5}})
                                            for i in range(3000)]
            start = time.monotonic()
            call = g.session(iter(msgs), timeout=60)
            stop.wait(20)  # never reads, for 20 s
            call.cancel()
            stats.add("session_not_reading", time.monotonic() - start, "cancelled")

    threads = [threading.Thread(target=submitter),
               threading.Thread(target=paper, args=(0,)), threading.Thread(target=paper, args=(1,)),
               threading.Thread(target=stats_reader), threading.Thread(target=healthz),
               threading.Thread(target=session_reading), threading.Thread(target=session_not_reading)]
    threads += [threading.Thread(target=watcher, args=(n,)) for n in range(4)]
    threads += [threading.Thread(target=paths, args=(n,)) for n in range(2)]
    started = time.monotonic()
    for t in threads:
        t.daemon = True
        t.start()
    warm = min(60.0, args.seconds / 5)
    time.sleep(warm)
    rss_start = rss_kb(server.pid)
    samples = [rss_start]
    while time.monotonic() - started < args.seconds:
        time.sleep(10)
        samples.append(rss_kb(server.pid))
    stop.set()
    elapsed = time.monotonic() - started
    rss_end = rss_kb(server.pid)
    for t in threads:
        t.join(timeout=120)
    # Every submitted run stored once.
    deadline = time.monotonic() + 600
    stored = dupes = missing = 0
    for eid, planned in submitted:
        while time.monotonic() < deadline:
            _, body, _ = http(base, "GET", f"/v1/experiments/{eid}")
            if json.loads(body)["status"] in ("done", "failed", "cancelled"):
                break
            time.sleep(0.5)
        _, body, _ = http(base, "GET", f"/v1/experiments/{eid}/runs?limit=1000")
        runs = json.loads(body)["runs"]
        keys = [(r["world"], r["planner"], r["run_index"]) for r in runs]
        stored += len(keys)
        dupes += len(keys) - len(set(keys))
        missing += planned - len(set(keys))
    server.terminate()
    server.wait(timeout=60)
    if stop_pg:
        subprocess.run(stop_pg, stdout=subprocess.DEVNULL)
    shutil.rmtree(tmp, ignore_errors=True)
    report = {
        "db": args.db,
        "seconds": round(elapsed, 1),
        "machine": f"{os.cpu_count()} cores",
        "ops": stats.report(elapsed),
        "rss_mb": {"after_warm_up": round(rss_start / 1024, 1), "end": round(rss_end / 1024, 1),
                   "max": round(max(samples) / 1024, 1),
                   # One sample a minute (every sixth of the 10 s samples), to
                   # tell growth that levels off from growth that does not.
                   "per_minute": [round(k / 1024, 1) for k in samples[::6]]},
        "runs": {"experiments": len(submitted), "planned": sum(p for _, p in submitted),
                 "stored": stored, "doubled": dupes, "missing": missing},
    }
    print(json.dumps(report, indent=1))
    ok = dupes == 0 and missing == 0 and report["ops"].get("healthz", {}).get("p99_ms", 1e9) < 50
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
