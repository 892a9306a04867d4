#!/usr/bin/env python3
"""Writes a plain glTF 2.0 binary (GLB) of a potroll sample OBJ: positions, TEXCOORD_0 (v flipped
to glTF's top-left origin), u32 indices, one material whose base colour texture is the sample's
PNG, embedded. Input for gltf-transform in make.sh; standard library only."""
import json, struct, sys

obj, png, out = sys.argv[1:4]
v, vt, key, pos, uv, idx = [], [], {}, [], [], []
for line in open(obj):
    w = line.split()
    if not w:
        continue
    if w[0] == "v":
        v.append(tuple(map(float, w[1:4])))
    elif w[0] == "vt":
        vt.append(tuple(map(float, w[1:3])))
    elif w[0] == "f":
        corners = []
        for c in w[1:]:
            p = c.split("/")
            k = (int(p[0]), int(p[1]) if len(p) > 1 and p[1] else 0)
            if k not in key:
                key[k] = len(pos)
                pos.append(v[k[0] - 1])
                u = vt[k[1] - 1] if k[1] else (0.0, 0.0)
                uv.append((u[0], 1.0 - u[1]))
            corners.append(key[k])
        for i in range(1, len(corners) - 1):
            idx += [corners[0], corners[i], corners[i + 1]]

def pad(b, c=b"\0"):
    return b + c * (-len(b) % 4)

pb = b"".join(struct.pack("<3f", *p) for p in pos)
ub = b"".join(struct.pack("<2f", *t) for t in uv)
ib = struct.pack("<%dI" % len(idx), *idx)
img = open(png, "rb").read()
bin_, views = b"", []
for data in (pb, ub, ib, img):
    views.append({"buffer": 0, "byteOffset": len(bin_), "byteLength": len(data)})
    bin_ = pad(bin_ + data)
lo = [min(p[k] for p in pos) for k in range(3)]
hi = [max(p[k] for p in pos) for k in range(3)]
doc = {
    "asset": {"version": "2.0", "generator": "potroll tests/data/obj2glb.py"},
    "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "pot"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
    "materials": [{"name": "glaze", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0}}],
    "textures": [{"source": 0}], "images": [{"bufferView": 3, "mimeType": "image/png"}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3", "min": lo, "max": hi},
        {"bufferView": 1, "componentType": 5126, "count": len(uv), "type": "VEC2"},
        {"bufferView": 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"},
    ],
    "bufferViews": views, "buffers": [{"byteLength": len(bin_)}],
}
js = pad(json.dumps(doc).encode(), b" ")
glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(bin_))
glb += struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(bin_), b"BIN\0") + bin_
open(out, "wb").write(glb)
print(out, len(pos), "vertices", len(idx) // 3, "triangles")
