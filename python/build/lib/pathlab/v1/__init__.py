"""pathlab's generated gRPC messages and stubs (tools/generate_proto.py)."""
