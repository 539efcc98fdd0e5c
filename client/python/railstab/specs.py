"""Job specs: a dict, a JSON file or text, or a ``railstab.v1.JobSpec``.

A spec is the proto3 JSON form of ``railstab.v1.JobSpec`` (docs/api.md, "Job
specs as JSON"), converted with ``google.protobuf.json_format``. As in the
CLI, a track given as ``{"file": "track.csv"}`` is read here (relative to the
spec file, or to ``base_dir`` for a dict) and sent as rows: the server never
reads client paths.
"""
from __future__ import annotations

import copy
import csv
import json
import os
import re
from pathlib import Path
from typing import Any, Mapping, Optional, Union

from google.protobuf import json_format

from .errors import SpecError
from .v1 import spec_pb2

SpecLike = Union[Mapping[str, Any], str, "os.PathLike[str]", spec_pb2.JobSpec]

__all__ = ["SpecLike", "load_spec", "spec_to_dict"]

# Where a JobSpec can hold a Track (spec_file.cc in the CLI does the same).
_TRACK_PATHS = [
    ("linear_simulation", "track"),
    ("vehicle_simulation", "track"),
    ("optimisation", "case", "track"),
]
_TRACK_CHANNELS = ("alignment", "vertical", "cross_level", "gauge")


def _camel_to_snake(name: str) -> str:
    return re.sub(r"(?<=[a-z0-9])([A-Z])", lambda m: "_" + m.group(1).lower(), name)


def _parse_error(error: json_format.ParseError, source: str) -> SpecError:
    """A SpecError naming the field of protobuf's JSON parse message."""
    text = str(error).split("\n")[0]
    field = None
    unknown = re.search(r'has no field named "([^"]+)" at "([^"]+)"', text)
    if unknown:
        path = unknown.group(2).split(".")[1:]  # drop the message name "JobSpec"
        field = ".".join([_camel_to_snake(p) for p in path] + [_camel_to_snake(unknown.group(1))])
        text = f"{field}: no such field in railstab.v1.JobSpec ({text})"
    else:
        at = (re.search(r'at "?JobSpec\.(\w+(?:\.\w+)*)', text)
              or re.search(r"for field (\w+(?:\.\w+)*)", text))
        if at:
            field = ".".join(_camel_to_snake(p) for p in at.group(1).split("."))
    return SpecError(f"{source}: {text}", "INVALID_ARGUMENT", field)


def _get(tree: Mapping[str, Any], *keys: str) -> Optional[Any]:
    """tree[k1][k2]... accepting snake_case or lowerCamelCase keys."""
    node: Any = tree
    for key in keys:
        if not isinstance(node, Mapping):
            return None
        camel = re.sub(r"_([a-z])", lambda m: m.group(1).upper(), key)
        node = node.get(key, node.get(camel))
    return node


def _resolve_track_file(track: dict, base_dir: Path, where: str) -> None:
    """Replaces track["file"] by distance and channel rows read from the CSV."""
    name = track.pop("file")
    if any(k in track for k in ("distance", "alignment", "vertical", "cross_level", "crossLevel")):
        raise SpecError(f"{where}.file {name}: a track is either a file or rows, not both",
                        field=f"{where}.file")
    path = base_dir / name
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(row for row in f if row.strip() and not row.startswith("#")))
    except OSError as e:
        raise SpecError(f"{where}.file: cannot read track file {path}: {e.strerror}",
                        field=f"{where}.file") from e
    if not rows or rows[0][0].strip() != "distance":
        raise SpecError(f"{where}.file {path}: the header must start with 'distance'",
                        field=f"{where}.file")
    header = [h.strip() for h in rows[0]]
    unknown = [h for h in header[1:] if h not in _TRACK_CHANNELS]
    if unknown:
        raise SpecError(f"{where}.file {path}: unknown column {unknown[0]!r} "
                        f"(distance, then any of {', '.join(_TRACK_CHANNELS)})", field=f"{where}.file")
    columns: dict[str, list[float]] = {h: [] for h in header}
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise SpecError(f"{where}.file {path}:{line}: {len(row)} values, expected {len(header)}",
                            field=f"{where}.file")
        try:
            for h, value in zip(header, row):
                columns[h].append(float(value))
        except ValueError as e:
            raise SpecError(f"{where}.file {path}:{line}: {e}", field=f"{where}.file") from e
    if any(v != 0.0 for v in columns.pop("gauge", [])):
        raise SpecError(f"{where}.file {path}: no model applies a gauge irregularity, so the gauge "
                        "column must be absent or all 0", field=f"{where}.file")
    track.update(columns)


def _resolve_tracks(tree: dict, base_dir: Path) -> None:
    for path in _TRACK_PATHS:
        track = _get(tree, *path)
        if isinstance(track, dict) and "file" in track:
            _resolve_track_file(track, base_dir, ".".join(path))


def load_spec(spec: SpecLike, base_dir: Union[str, "os.PathLike[str]", None] = None) -> spec_pb2.JobSpec:
    """Converts ``spec`` to a ``railstab.v1.JobSpec``.

    ``spec`` is a dict in the proto3 JSON form, a path to a JSON file, JSON
    text (a string starting with ``{``), or a JobSpec message (used as is).
    Raises :class:`SpecError` naming the field for an unknown field or a
    value of the wrong type; the server checks the values (``Client.submit``).
    """
    if isinstance(spec, spec_pb2.JobSpec):
        return spec
    source = "spec"
    if isinstance(spec, Mapping):
        tree = copy.deepcopy(dict(spec))
        base = Path(base_dir) if base_dir is not None else Path.cwd()
    elif isinstance(spec, (str, os.PathLike)):
        text = os.fspath(spec)
        if text.lstrip().startswith("{"):
            base = Path(base_dir) if base_dir is not None else Path.cwd()
        else:
            path = Path(text)
            source = str(path)
            try:
                text = path.read_text()
            except OSError as e:
                raise SpecError(f"cannot read spec file {path}: {e.strerror}", field=None) from e
            base = Path(base_dir) if base_dir is not None else path.parent
        try:
            tree = json.loads(text)
        except json.JSONDecodeError as e:
            raise SpecError(f"{source}: not valid JSON: {e}", field=None) from e
        if not isinstance(tree, dict):
            raise SpecError(f"{source}: a spec is a JSON object", field=None)
    else:
        raise TypeError(f"spec must be a dict, a path, JSON text or a JobSpec, not {type(spec).__name__}")
    _resolve_tracks(tree, base)
    try:
        return json_format.ParseDict(tree, spec_pb2.JobSpec())
    except json_format.ParseError as e:
        raise _parse_error(e, source) from None


def spec_to_dict(spec: spec_pb2.JobSpec) -> dict:
    """The JSON form of a JobSpec, with proto field names (snake_case)."""
    return json_format.MessageToDict(spec, preserving_proto_field_name=True)
