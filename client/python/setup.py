"""Builds the railstab.v1 stubs into the wheel (pyproject.toml has the metadata).

The .proto files are the project's proto/ (two folders up), or
$RAILSTAB_PROTO_DIR. The stubs go into the build folder only, never into
client/python/railstab/.
"""
import os
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import generate_stubs  # noqa: E402


class BuildPyWithStubs(build_py):
    def run(self):
        super().run()
        proto_dir = Path(os.environ.get("RAILSTAB_PROTO_DIR", HERE.parent.parent / "proto"))
        generate_stubs.generate(proto_dir, Path(self.build_lib))

    def find_package_modules(self, package, package_dir):
        # railstab.v1 exists only once generated; nothing to collect from the tree.
        if package == "railstab.v1":
            return []
        return super().find_package_modules(package, package_dir)

    def check_package(self, package, package_dir):
        if package == "railstab.v1":
            return None
        return super().check_package(package, package_dir)


setup(cmdclass={"build_py": BuildPyWithStubs})
