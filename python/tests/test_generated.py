"""The checked-in generated code is what grpcio-tools makes of proto/ now."""

import importlib.util
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.join(HERE, "..", "src", "pathlab", "v1")


def test_the_checked_in_grpc_code_matches_proto() -> None:
    spec = importlib.util.spec_from_file_location("generate_proto", os.path.join(HERE, "..", "tools", "generate_proto.py"))
    assert spec and spec.loader
    generate = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generate)
    with tempfile.TemporaryDirectory() as out:
        for path in generate.generate(out):
            name = os.path.basename(path)
            with open(path, "rb") as fresh, open(os.path.join(PACKAGE, name), "rb") as kept:
                assert fresh.read() == kept.read(), (
                    f"python/src/pathlab/v1/{name} is stale: run python3 python/tools/generate_proto.py"
                )


def test_the_installed_package_is_typed() -> None:
    import pathlab

    root = os.path.dirname(pathlab.__file__)
    assert os.path.exists(os.path.join(root, "py.typed"))
    assert os.path.exists(os.path.join(root, "v1", "pathlab_pb2.pyi"))
    assert sys.version_info >= (3, 10)
