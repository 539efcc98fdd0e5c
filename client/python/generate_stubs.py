#!/usr/bin/env python3
"""Generates the railstab.v1 Python modules (messages and gRPC stubs) from proto/.

Used by the CMake build (client/python/CMakeLists.txt) and by setup.py, so
both produce the same files. The stubs are build output: they are written
into OUT/railstab/v1/ and never into the source tree.

    generate_stubs.py --proto-dir proto --out build/python [--protoc PATH] [--plugin PATH]

The compiler is the system protoc (Debian package protobuf-compiler, 3.21 on
Debian 12) with grpc_python_plugin (protobuf-compiler-grpc). The protoc that
Debian 12's python3-grpc-tools bundles is 3.5.1 and refuses the proto3
`optional` fields of spec.proto, so `python3 -m grpc_tools.protoc` is only
the fallback when the plugin is missing, and works only with a newer
grpc_tools (protoc >= 3.15).
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

PROTOS = ["railstab/v1/spec.proto", "railstab/v1/result.proto", "railstab/v1/job_service.proto"]
# The modules a successful run leaves in OUT/railstab/v1/.
OUTPUTS = ["__init__.py"] + [
    Path(p).stem + suffix for p in PROTOS for suffix in ("_pb2.py", "_pb2_grpc.py")
]


def compiler_command(protoc: str | None, plugin: str | None) -> list[str]:
    """The protoc command line up to (not including) the -I and output flags."""
    protoc = protoc or shutil.which("protoc")
    plugin = plugin or shutil.which("grpc_python_plugin")
    if protoc and plugin:
        return [protoc, f"--plugin=protoc-gen-grpc_python={plugin}"]
    try:
        import grpc_tools  # noqa: F401  (only to know whether it is there)
    except ImportError:
        grpc_tools = None
    if grpc_tools is None:
        raise SystemExit(
            "generate_stubs: need protoc and grpc_python_plugin (Debian: protobuf-compiler, "
            "protobuf-compiler-grpc) or grpcio-tools with protoc >= 3.15")
    return [sys.executable, "-m", "grpc_tools.protoc"]


def generate(proto_dir: Path, out_dir: Path, protoc: str | None = None,
             plugin: str | None = None) -> list[Path]:
    """Writes the modules into out_dir/railstab/v1/ and returns their paths."""
    proto_dir = proto_dir.resolve()
    for rel in PROTOS:
        if not (proto_dir / rel).is_file():
            raise SystemExit(f"generate_stubs: {proto_dir / rel} not found")
    package_dir = out_dir / "railstab" / "v1"
    package_dir.mkdir(parents=True, exist_ok=True)
    command = compiler_command(protoc, plugin) + [
        f"-I{proto_dir}", f"--python_out={out_dir}", f"--grpc_python_out={out_dir}"] + PROTOS
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit(f"generate_stubs: {' '.join(command)} failed:\n{result.stderr}")
    init = package_dir / "__init__.py"
    init.write_text('"""Generated from proto/railstab/v1/ (generate_stubs.py); do not edit."""\n')
    return [package_dir / name for name in OUTPUTS]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    here = Path(__file__).resolve().parent
    parser.add_argument("--proto-dir", type=Path, default=here.parent.parent / "proto")
    parser.add_argument("--out", type=Path, required=True, help="folder that gets railstab/v1/")
    parser.add_argument("--protoc", default=os.environ.get("RAILSTAB_PROTOC"))
    parser.add_argument("--plugin", default=os.environ.get("RAILSTAB_GRPC_PYTHON_PLUGIN"))
    parser.add_argument("--stamp", type=Path, help="file touched after success (CMake)")
    args = parser.parse_args()
    generate(args.proto_dir, args.out, args.protoc, args.plugin)
    if args.stamp:
        args.stamp.write_text("")
    return 0


if __name__ == "__main__":
    sys.exit(main())
