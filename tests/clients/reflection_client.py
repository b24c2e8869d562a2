"""A generic gRPC client that knows nothing of pathlab's .proto: it learns the
services and message types from server reflection (grpcio-reflection speaks only
grpc.reflection.v1alpha), then calls Planning/Plan and Health/Check with messages
built from those descriptors. Prints one JSON object. Usage: reflection_client.py HOST:PORT
"""
import json
import sys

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
        "health": call(
            channel,
            pool,
            "grpc.health.v1.Health",
            "Check",
            {"service": "pathlab.v1.Experiments"},
        ),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
