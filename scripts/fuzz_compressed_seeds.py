#!/usr/bin/env python3
"""Seeds for fuzz/fuzz_gltf_compressed.cpp (scripts/fuzz.sh gltf_compressed).

Reads the compressed .glb files of a folder (tests/io/compressed) and writes,
for each mesh primitive, its compressed streams behind the header the fuzz
target reads (see the comment at the top of fuzz/fuzz_gltf_compressed.cpp):
a Draco primitive's bitstream, or a meshopt primitive's POSITION, indices
and NORMAL streams with the counts, modes, filters and strides of the file.

    scripts/fuzz_compressed_seeds.py IN_DIR OUT_DIR
"""
import json
import os
import struct
import sys


def read_glb(path):
    data = open(path, "rb").read()
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    return doc, data[20 + n + 8:]


def u16(x):
    return struct.pack("<H", min(max(x, 0), 0xFFFF))


def stream(doc, binary, accessor):
    view = doc["bufferViews"][doc["accessors"][accessor]["bufferView"]]
    ext = view["extensions"]["EXT_meshopt_compression"]
    at = ext.get("byteOffset", 0)
    return binary[at:at + ext["byteLength"]], ext


def seed(doc, binary, p):
    count = doc["accessors"][p["attributes"]["POSITION"]]["count"]
    triangles = doc["accessors"][p["indices"]]["count"] // 3
    draco = p.get("extensions", {}).get("KHR_draco_mesh_compression")
    if draco:
        view = doc["bufferViews"][draco["bufferView"]]
        at = view.get("byteOffset", 0)
        wide = doc["accessors"][p["indices"]]["componentType"] == 5125
        return b"\0" + u16(count) + u16(triangles) + bytes([1 if wide else 0]) + binary[at:at + view["byteLength"]]
    pos, pext = stream(doc, binary, p["attributes"]["POSITION"])
    idx, iext = stream(doc, binary, p["indices"])
    flags = (1 if iext["mode"] == "INDICES" else 0) | (2 if pext["byteStride"] == 8 else 0)
    flags |= 4 if pext.get("filter") == "EXPONENTIAL" else 0
    flags |= 32 if iext["byteStride"] == 4 else 0
    normals = b""
    if "NORMAL" in p["attributes"]:
        normals, next_ = stream(doc, binary, p["attributes"]["NORMAL"])
        flags |= 8 | (16 if next_.get("filter") == "OCTAHEDRAL" else 0)
    return b"\1" + u16(count) + u16(triangles) + bytes([flags]) + u16(len(pos)) + u16(len(idx)) + pos + idx + normals


def main():
    src, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    for name in sorted(os.listdir(src)):
        if not name.endswith(".glb"):
            continue
        doc, binary = read_glb(os.path.join(src, name))
        for m, mesh in enumerate(doc.get("meshes", [])):
            for k, p in enumerate(mesh["primitives"]):
                if "indices" not in p:
                    continue
                with open(os.path.join(out, "%s-%d-%d" % (name, m, k)), "wb") as f:
                    f.write(seed(doc, binary, p))


if __name__ == "__main__":
    main()
