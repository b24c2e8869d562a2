"""A generic gRPC client that knows nothing of pathlab's .proto: it learns the
services and message types from server reflection (grpcio-reflection speaks only
grpc.reflection.v1alpha), then calls Planning/Plan, Maps/CreateMap (a 20 x 10 map
with a wall, cells as bytes), Paths/Plan on that map, Experiments/Submit with typed
parameters and a robot (enums by name), Experiments/Get until the experiment is
done, Experiments/ListRuns (typed runs), and Health/Check, with messages built from
those descriptors. Prints one JSON object. Usage: reflection_client.py HOST:PORT
"""
import base64
import json
import sys
import time

import grpc
from google.protobuf import json_format, message_factory
from google.protobuf.descriptor_pool import DescriptorPool
from grpc_reflection.v1alpha.proto_reflection_descriptor_database import (
    ProtoReflectionDescriptorDatabase,
)


def call(channel, pool, service, method, request):
    m = pool.FindServiceByName(service).FindMethodByName(method)
    req_cls = message_factory.GetMessageClass(m.input_type)
    resp_cls = message_factory.GetMessageClass(m.output_type)
    stub = channel.unary_unary(
        f"/{service}/{method}",
        request_serializer=req_cls.SerializeToString,
        response_deserializer=resp_cls.FromString,
    )
    reply = stub(json_format.ParseDict(request, req_cls()), timeout=120)
    return json_format.MessageToDict(reply, preserving_proto_field_name=True)


def room():
    """20 x 10 cells of 0.1 m from (-1, -0.5): a wall at column 10, rows 0..6."""
    w, h = 20, 10
    cells = bytearray(w * h)
    for y in range(7):
        cells[y * w + 10] = 100
    return {
        "name": "py-room",
        "info": {"resolution": 0.1, "width": w, "height": h,
                 "origin": {"x": -1.0, "y": -0.5}},
        "data": base64.b64encode(bytes(cells)).decode(),
    }


def main():
    channel = grpc.insecure_channel(sys.argv[1])
    db = ProtoReflectionDescriptorDatabase(channel)
    pool = DescriptorPool(db)
    out = {
        "services": sorted(db.get_services()),
        "plan": call(
            channel,
            pool,
            "pathlab.v1.Planning",
            "Plan",
            {"world_id": "easy", "planner": "astar", "seed": 3},
        ),
        "create_map": call(
            channel,
            pool,
            "pathlab.v1.Maps",
            "CreateMap",
            {"map": room()},
        ),
        "path": call(
            channel,
            pool,
            "pathlab.v1.Paths",
            "Plan",
            {"map": "py-room", "start": {"x": -0.75, "y": -0.35},
             "goal": {"x": 0.75, "y": -0.35}, "robot_radius": 0.1, "algorithm": "jps"},
        ),
        "submitted": call(
            channel,
            pool,
            "pathlab.v1.Experiments",
            "Submit",
            {"worlds": ["easy"], "planners": ["astar"], "runs": 2, "seed": 3,
             "robot": "ROBOT_JACKAL",
             "params": {"sim": {"max_speed": 0.4}, "planner": {"population": 12}}},
        ),
        "health": call(
            channel,
            pool,
            "grpc.health.v1.Health",
            "Check",
            {"service": "pathlab.v1.Experiments"},
        ),
    }
    experiment = {"id": out["submitted"]["id"]}
    deadline = time.monotonic() + 120
    while True:
        got = call(channel, pool, "pathlab.v1.Experiments", "Get", experiment)
        if got["status"] == "EXPERIMENT_STATUS_DONE" or time.monotonic() > deadline:
            break
        time.sleep(0.2)
    out["experiment"] = got
    out["runs"] = call(channel, pool, "pathlab.v1.Experiments", "ListRuns", experiment)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
