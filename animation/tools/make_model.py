#!/usr/bin/env python3
"""Generates a character's glTF 2.0 model from its TOML description (one rigid mesh per joint).

Usage: make_model.py MODEL.toml OUT.gltf

MODEL.toml lists [[joint]] tables, parents first (see config/default/models/kobito_model.toml).
The output is one self-contained .gltf file (buffer embedded as a data URI): one node per joint,
named after it, with its rest translation and its mesh; flat-shaded, one material per joint colour.
The output is written beside the target and renamed over it, so a failed run leaves the old file.
"""
import base64
import json
import os
import struct
import sys
import tomllib


def box_faces(lo, hi):
    """Six quads of an axis-aligned box, counter-clockwise seen from outside."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    c = lambda i, j, k: ((x0, x1)[i], (y0, y1)[j], (z0, z1)[k])
    return [
        [c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)],  # +x
        [c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)],  # -x
        [c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)],  # +y
        [c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)],  # -y
        [c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)],  # +z
        [c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)],  # -z
    ]


def pyramid_faces(lo, hi, apex):
    """A rectangular base at lo's y (facing down) and four triangles up to the apex."""
    y = lo[1]
    a, b = (lo[0], y, lo[2]), (hi[0], y, lo[2])
    c, d = (hi[0], y, hi[2]), (lo[0], y, hi[2])
    apex = tuple(apex)
    return [[a, b, c, d], [b, a, apex], [c, b, apex], [d, c, apex], [a, d, apex]]


def normal(face):
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = face[0], face[1], face[2]
    ux, uy, uz, vx, vy, vz = bx - ax, by - ay, bz - az, cx - ax, cy - ay, cz - az
    n = (uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx)
    length = sum(v * v for v in n) ** 0.5
    return tuple(v / length for v in n)


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    with open(argv[1], "rb") as f:
        doc = tomllib.load(f)
    joints = doc["joint"]
    index = {}
    blob = bytearray()
    gltf = {"asset": {"version": "2.0", "generator": "kobito animation/tools/make_model.py"},
            "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [],
            "accessors": [], "bufferViews": [], "buffers": []}

    def add_view(data, target):
        while len(blob) % 4:
            blob.append(0)
        gltf["bufferViews"].append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data),
                                    "target": target})
        blob.extend(data)
        return len(gltf["bufferViews"]) - 1

    for j in joints:
        name = j["name"]
        if name in index:
            sys.exit(f"{argv[1]}: joint '{name}' is listed twice")
        faces = box_faces(*j["box_m"]) if "box_m" in j else pyramid_faces(*j["pyramid_m"])
        positions, normals, indices = [], [], []
        for face in faces:
            n = normal(face)
            base = len(positions)
            positions += face
            normals += [n] * len(face)
            indices += [base + k for i in range(1, len(face) - 1) for k in (0, i, i + 1)]
        pos_view = add_view(b"".join(struct.pack("<3f", *p) for p in positions), 34962)
        nrm_view = add_view(b"".join(struct.pack("<3f", *p) for p in normals), 34962)
        idx_view = add_view(struct.pack(f"<{len(indices)}H", *indices), 34963)
        acc = gltf["accessors"]
        acc.append({"bufferView": pos_view, "componentType": 5126, "count": len(positions),
                    "type": "VEC3", "min": [min(p[i] for p in positions) for i in range(3)],
                    "max": [max(p[i] for p in positions) for i in range(3)]})
        acc.append({"bufferView": nrm_view, "componentType": 5126, "count": len(normals),
                    "type": "VEC3"})
        acc.append({"bufferView": idx_view, "componentType": 5123, "count": len(indices),
                    "type": "SCALAR"})
        gltf["materials"].append({"name": name, "pbrMetallicRoughness": {
            "baseColorFactor": list(j["color"]) + [1.0], "metallicFactor": 0.0,
            "roughnessFactor": 0.8}})
        n_acc, n_mat = len(acc), len(gltf["materials"]) - 1
        gltf["meshes"].append({"name": name, "primitives": [{
            "attributes": {"POSITION": n_acc - 3, "NORMAL": n_acc - 2}, "indices": n_acc - 1,
            "material": n_mat}]})
        node = {"name": name, "translation": list(j["offset_m"]), "mesh": len(gltf["meshes"]) - 1}
        index[name] = len(gltf["nodes"])
        gltf["nodes"].append(node)
        parent = j.get("parent")
        if parent is None:
            gltf["scenes"][0]["nodes"].append(index[name])
        elif parent not in index:
            sys.exit(f"{argv[1]}: joint '{name}': parent '{parent}' must be listed before it")
        else:
            gltf["nodes"][index[parent]].setdefault("children", []).append(index[name])

    gltf["buffers"].append({"byteLength": len(blob), "uri": "data:application/octet-stream;base64,"
                            + base64.b64encode(bytes(blob)).decode("ascii")})
    tmp = argv[2] + ".tmp"
    with open(tmp, "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")
    os.replace(tmp, argv[2])


if __name__ == "__main__":
    main(sys.argv)
