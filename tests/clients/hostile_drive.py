"""Issue 43's hostile clients with grpcio's own defaults, on one channel:
three sessions keeping to the protocol, one that stops reading its answers
but sends an observation every 50 ms, one that floods. Prints one JSON line:
what each ended with. tests/it/python_clients.rs runs it against a server
with --drive-idle-seconds 1 and holds the outcome."""

import json
import os
import queue
import threading
import time

import grpc

from pathlab.v1 import pathlab_pb2 as pb
from pathlab.v1 import pathlab_pb2_grpc as rpc

channel = grpc.insecure_channel(os.environ["PATHLAB_GRPC"])
drive = rpc.DriveStub(channel)
room = pb.Bounds(min=pb.Point(x=-1, y=-1), max=pb.Point(x=5, y=4))


def opened():
    requests = queue.Queue()
    requests.put(pb.DriveRequest(open=pb.DriveOpen(planner="astar", goal=pb.Point(x=4, y=3), bounds=room)))
    answers = drive.Session(iter(requests.get, None))
    first = next(answers)
    assert first.HasField("opened"), first
    return requests, answers


def observation(t, answered):
    return pb.DriveRequest(
        observation=pb.Observation(t=t, pose=pb.Pose2D(x=0, y=0, theta=0)), answered=answered
    )


def end_of(answers):
    """Reads on until the stream ends: (answers read, its status code name
    and message)."""
    read = 0
    try:
        for _ in answers:
            read += 1
    except grpc.RpcError as e:
        return read, e.code().name, e.details()
    return read, "OK", ""


results = {}


def steady(k, stop):
    requests, answers = opened()
    read, t = 1, 0.0
    try:
        while not stop.is_set():
            t += 0.001
            requests.put(observation(t, read))
            read = next(answers).sequence
            time.sleep(0.005)
        results[f"steady{k}"] = {"read": read, "code": "OK"}
    except grpc.RpcError as e:
        results[f"steady{k}"] = {"read": read, "code": e.code().name}
    requests.put(None)


stop = threading.Event()
threads = [threading.Thread(target=steady, args=(k, stop)) for k in range(3)]
for th in threads:
    th.start()
time.sleep(0.3)

# Stops reading after the open's answer, sends at 20 Hz for 4 s.
unread_requests, unread = opened()
started = time.monotonic()
k = 0
while time.monotonic() - started < 4.0:
    unread_requests.put(observation(0.05 * k, 1))
    k += 1
    time.sleep(0.05)
read, code, message = end_of(unread)
results["unread"] = {"read": read, "code": code, "message": message, "sent": k}

# Floods: 50,000 observations as fast as grpcio takes them, reading nothing.
flood_requests, flood = opened()
for k in range(50_000):
    flood_requests.put(observation(0.001 * k, 1))
read, code, message = end_of(flood)
results["flood"] = {"read": read, "code": code, "message": message}
flood_requests.put(None)

stop.set()
for th in threads:
    th.join()
print(json.dumps(results, sort_keys=True))
