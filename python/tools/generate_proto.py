#!/usr/bin/env python3
"""Writes pathlab's generated gRPC code from ../proto/ into src/ (or DIR).

    python3 python/tools/generate_proto.py [DIR]

The code is checked in (so `pip install ./python` needs no compiler);
tests/test_generated.py runs this into a temporary directory and fails when
the checked-in files differ. grpcio-tools is pinned in pyproject.toml's
`test` extra: another version writes other bytes.
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
PROTO = os.path.join(HERE, "..", "..", "proto")
FILES = ("pathlab_pb2.py", "pathlab_pb2.pyi", "pathlab_pb2_grpc.py")


def generate(out: str) -> list[str]:
    """Runs protoc on proto/pathlab/v1/pathlab.proto into `out`; the paths written."""
    from grpc_tools import protoc

    code = protoc.main(
        [
            "protoc",
            f"-I{PROTO}",
            f"-I{os.path.join(os.path.dirname(protoc.__file__), '_proto')}",
            f"--python_out={out}",
            f"--pyi_out={out}",
            f"--grpc_python_out={out}",
            os.path.join(PROTO, "pathlab", "v1", "pathlab.proto"),
        ]
    )
    if code != 0:
        raise RuntimeError("protoc failed on proto/pathlab/v1/pathlab.proto")
    return [os.path.join(out, "pathlab", "v1", f) for f in FILES]


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "src")
    for path in generate(out):
        print(path)
