#!/usr/bin/env python3
"""Checks the FACET_talking_head JSON schemas (draft 2020-12) against the golden asset.

usage: check_schema.py SCHEMA_DIR ASSET.glb
Exit 0: every schema is a valid draft 2020-12 schema, the asset's extension object validates, and
copies with a required property removed or a value out of range do not. Exit 77 (skipped) when
the python3 jsonschema module is missing; 1 on any failure.
"""
import copy
import json
import pathlib
import struct
import sys

try:
    import jsonschema
    import referencing
except ImportError:
    print("python3-jsonschema is not installed: skipped")
    sys.exit(77)


def glb_json(path):
    data = pathlib.Path(path).read_bytes()
    if data[:4] != b"glTF":
        raise SystemExit(f"{path}: not a binary glTF")
    length = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20:20 + length])


def main():
    schema_dir = pathlib.Path(sys.argv[1])
    doc = glb_json(sys.argv[2])
    resources = []
    for f in sorted(schema_dir.glob("*.schema.json")):
        s = json.loads(f.read_text())
        jsonschema.Draft202012Validator.check_schema(s)
        if s.get("$id") != f.name:
            raise SystemExit(f"{f.name}: $id must be the file name, is {s.get('$id')}")
        resources.append((f.name, referencing.Resource.from_contents(s)))
    registry = referencing.Registry().with_resources(resources)
    root = json.loads((schema_dir / "FACET_talking_head.schema.json").read_text())
    validator = jsonschema.Draft202012Validator(root, registry=registry)
    ext = doc["extensions"]["FACET_talking_head"]
    errors = list(validator.iter_errors(ext))
    for e in errors:
        print("golden asset:", "/".join(str(p) for p in e.absolute_path), e.message)
    if errors:
        return 1
    if "FACET_talking_head" not in doc.get("extensionsUsed", []) or "FACET_talking_head" in doc.get("extensionsRequired", []):
        print("golden asset: the extension must be in extensionsUsed only")
        return 1
    # The schemas must also reject: each of these edits has to produce at least one error.
    edits = {
        "no version": lambda e: e.pop("version"),
        "version not MAJOR.MINOR": lambda e: e.__setitem__("version", "1"),
        "frameRate 0": lambda e: e.__setitem__("frameRate", 0),
        "one camera": lambda e: e["cameras"].pop(),
        "no view texcoord": lambda e: e["views"][0].pop("texcoord"),
        "mask channels 5": lambda e: e["views"][1]["mask"].__setitem__("channels", 5),
        "modes missing with modeCount 3": lambda e: e["shape"].pop("modes"),
        "means missing": lambda e: e["phonemes"].pop("means"),
        "rigidNode without rigidMesh": lambda e: e.pop("rigidMesh"),
        "focal length 0": lambda e: e["cameras"][0]["focalLength"].__setitem__(0, 0),
        "smoothnessOrder 3": lambda e: e["phonemes"].__setitem__("smoothnessOrder", 3),
        "inventory entry without symbol": lambda e: e["phonemes"]["inventory"][0].pop("symbol"),
    }
    failed = 0
    for name, edit in edits.items():
        bad = copy.deepcopy(ext)
        edit(bad)
        if validator.is_valid(bad):
            print(f"schema accepts a broken extension: {name}")
            failed += 1
    print(f"{len(resources)} schemas valid; golden asset validates; {len(edits) - failed}/{len(edits)} broken copies rejected")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
