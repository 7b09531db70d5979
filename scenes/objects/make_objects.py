#!/usr/bin/env python3
"""Writes the project's own glTF 2.0 test and example objects into this folder
(scenes/objects/; made by the project, CC0 like the rest of scenes/):

- box.gltf: the unit cube [-0.5, 0.5]^3, flat normals, base colour 0.5 grey;
- icosphere.gltf: the unit sphere as a subdivided icosahedron (1280 triangles,
  smooth normals), base colour (0.2, 0.45, 0.4);
- wreck.glb: a small boat's hull (12 m long, a lofted U-section that narrows
  to the bow) with a deckhouse, two materials (rust, weathered paint);
- panel.gltf + panel.png: a 1 m square sign facing its front (+z), textured
  with a 2 x 2 colour chart (red top-left, green top-right, blue bottom-left,
  yellow bottom-right as seen from the front; 64 x 64 texels, a white grid
  line between the cells), sampler clamp-to-edge.
- plate.gltf + plate_normal.png + plate_mr.png: the same 1 m square facing +z,
  light grey (0.8), with a normal texture whose top half (v < 1/2) tilts the
  normal 25 degrees toward +v (the image's bottom: the asset's -y) and whose
  bottom half tilts it toward -v (+y), and a metallic-roughness texture whose
  left half (u < 1/2, the asset's -x) is metal of roughness 0.45 and whose
  right half is a dielectric of roughness 0.7 (32 x 32 texels each).
- grate.gltf + grate.png: the same square with glTF's alpha MASK (cutoff 0.5):
  a 4 x 4 checker of solid cells and holes in the texture's alpha (RGBA PNG,
  32 x 32 texels; the top-left cell solid).

Run it again to rebuild the files bit for bit: python3 scenes/objects/make_objects.py

`python3 scenes/objects/make_objects.py --grid N OUT.glb` writes instead a
rippled N x N vertex sheet (2 (N - 1)^2 triangles; N = 708 gives 10^6) for
timing the load of a large mesh (BENCHMARKS.md); it needs numpy.
"""
import base64
import json
import math
import pathlib
import struct
import zlib

HERE = pathlib.Path(__file__).resolve().parent


def pack_mesh(prims):
    """prims: list of (positions, normals, indices, material). Returns (bin, bufferViews, accessors, primitives)."""
    blob = b""
    views, accessors, out = [], [], []
    for pos, nrm, idx, mat in prims:
        attrs = {}
        for name, data in (("POSITION", pos), ("NORMAL", nrm)):
            raw = b"".join(struct.pack("<3f", *v) for v in data)
            views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(raw)})
            acc = {"bufferView": len(views) - 1, "componentType": 5126, "count": len(data), "type": "VEC3"}
            if name == "POSITION":
                acc["min"] = [min(v[k] for v in data) for k in range(3)]
                acc["max"] = [max(v[k] for v in data) for k in range(3)]
            accessors.append(acc)
            attrs[name] = len(accessors) - 1
            blob += raw
        raw = b"".join(struct.pack("<I", i) for i in idx)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(raw)})
        accessors.append({"bufferView": len(views) - 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"})
        blob += raw
        out.append({"attributes": attrs, "indices": len(accessors) - 1, "mode": 4, "material": mat})
    return blob, views, accessors, out


def document(prims, materials, uri=None):
    blob, views, accessors, primitives = pack_mesh(prims)
    buf = {"byteLength": len(blob)}
    if uri is not None:
        buf["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    doc = {
        "asset": {"version": "2.0", "generator": "undersea scenes/objects/make_objects.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": primitives}],
        "materials": [{"name": n, "pbrMetallicRoughness": {"baseColorFactor": list(c) + [1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}} for n, c in materials],
        "buffers": [buf],
        "bufferViews": views,
        "accessors": accessors,
    }
    return doc, blob


def write_gltf(path, prims, materials):
    doc, _ = document(prims, materials, uri=True)
    with open(path, "w") as f:
        json.dump(doc, f, separators=(",", ":"))


def write_glb(path, prims, materials):
    write_glb_document(path, *document(prims, materials))


def write_glb_document(path, doc, blob):
    """A binary glTF: the header, the JSON chunk and the BIN chunk, each padded to 4 bytes."""
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    blob += b"\0" * (-len(blob) % 4)
    total = 12 + 8 + len(js) + 8 + len(blob)
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(blob), b"BIN\0") + blob)


def flat(tris):
    """Triangles [(a, b, c)] -> positions, flat normals, indices."""
    pos, nrm, idx = [], [], []
    for a, b, c in tris:
        u = [b[k] - a[k] for k in range(3)]
        v = [c[k] - a[k] for k in range(3)]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        l = math.sqrt(sum(x * x for x in n)) or 1.0
        for p in (a, b, c):
            idx.append(len(pos))
            pos.append(p)
            nrm.append([x / l for x in n])
    return pos, nrm, idx


def box_tris(lo, hi):
    p = [[(lo, hi)[(i >> k) & 1] for k in range(3)] for i in range(8)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    out = []
    for f in faces:
        out.append((p[f[0]], p[f[1]], p[f[2]]))
        out.append((p[f[0]], p[f[2]], p[f[3]]))
    return out


def icosphere(levels):
    t = (1 + 5 ** 0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    v = [[x / math.sqrt(sum(c * c for c in p)) for x in p] for p in v]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
         (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(levels):
        cache, nf = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = [(v[a][k] + v[b][k]) / 2 for k in range(3)]
                l = math.sqrt(sum(c * c for c in m))
                v.append([c / l for c in m])
                cache[key] = len(v) - 1
            return cache[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return v, [list(p) for p in v], [i for tri in f for i in tri]


def hull():
    """A lofted hull along +z (the asset's front), keel at y = 0, deck at y = 1.6 m."""
    length, beam, depth, n_len, n_sec = 12.0, 3.6, 1.6, 24, 12
    rings = []
    for i in range(n_len + 1):
        z = -length / 2 + length * i / n_len
        s = (z + length / 2) / length
        # Full beam aft, narrowing over the forward 40 % to a stem.
        w = beam / 2 * (1.0 if s < 0.6 else max(math.cos((s - 0.6) / 0.4 * math.pi / 2), 0.02))
        ring = []
        for j in range(n_sec + 1):
            a = math.pi * j / n_sec  # 0: starboard deck edge, pi: port deck edge
            x = w * math.cos(a)
            y = depth * (1 - math.sin(a) ** 0.7) if w > 0.05 else depth * (1 - math.sin(a))
            ring.append([x, y, z])
        rings.append(ring)
    tris = []
    for i in range(n_len):
        for j in range(n_sec):
            a, b, c, d = rings[i][j], rings[i][j + 1], rings[i + 1][j + 1], rings[i + 1][j]
            tris += [(a, b, c), (a, c, d)]
    # Deck (a fan over each ring's edge pair) and the transom.
    for i in range(n_len):
        a, b, c, d = rings[i][0], rings[i + 1][0], rings[i + 1][-1], rings[i][-1]
        tris += [(a, b, c), (a, c, d)]
    t = rings[0]
    for j in range(1, n_sec):
        tris.append((t[0], t[j + 1], t[j]))
    return tris


def write_png(path, w, h, rgb):
    """An 8-bit RGB PNG of rows of (r, g, b) tuples, or RGBA of (r, g, b, a) (zlib, no filter)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    colour_type = 6 if len(rgb[0][0]) == 4 else 2
    raw = b"".join(b"\0" + bytes(c for px in row for c in px) for row in rgb)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, colour_type, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


PANEL_CELLS = [[(200, 30, 30), (40, 170, 60)], [(40, 60, 200), (220, 200, 40)]]


def panel():
    """The sign: the texture and a quad in the asset's xy-plane facing +z. Seen
    from the front, the asset's +x (its left) is on the viewer's right, so u
    runs with +x and v (glTF: 0 at the image's top) against +y."""
    n = 64
    img = []
    for y in range(n):
        row = []
        for x in range(n):
            line = x in (31, 32) or y in (31, 32)
            row.append((235, 235, 235) if line else PANEL_CELLS[y // 32][x // 32])
        img.append(row)
    write_png(HERE / "panel.png", n, n, img)
    materials = [{"name": "chart", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 1.0}}]
    doc = quad_document(materials, [{"source": 0, "sampler": 0}], [{"uri": "panel.png"}])
    with open(HERE / "panel.gltf", "w") as f:
        json.dump(doc, f, separators=(",", ":"))


def quad_document(materials, textures, images):
    """The 1 m square of the sign and the plate (facing +z, u along +x, v against
    +y; triangles wound counter-clockwise seen from +z) with the given glTF parts."""
    c = [([-0.5, -0.5, 0.0], [0.0, 1.0]), ([0.5, -0.5, 0.0], [1.0, 1.0]), ([0.5, 0.5, 0.0], [1.0, 0.0]), ([-0.5, 0.5, 0.0], [0.0, 0.0])]
    pos = [p for p, _ in c]
    uv = [t for _, t in c]
    nrm = [[0.0, 0.0, 1.0]] * 4
    idx = [0, 1, 2, 0, 2, 3]
    blob = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *v) for v in nrm) + b"".join(struct.pack("<2f", *t) for t in uv) + b"".join(struct.pack("<I", i) for i in idx)
    return {
        "asset": {"version": "2.0", "generator": "undersea scenes/objects/make_objects.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "mode": 4, "material": 0}]}],
        "materials": materials,
        "textures": textures,
        "samplers": [{"wrapS": 33071, "wrapT": 33071}],
        "images": images,
        "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 24},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, -0.5, 0.0], "max": [0.5, 0.5, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5125, "count": 6, "type": "SCALAR"},
        ],
    }


# The plate's normal tilt [deg] and its halves' (metallic, roughness).
PLATE_TILT_DEG = 25.0
PLATE_HALVES = [(1.0, 0.45), (0.0, 0.7)]


def plate():
    """The plate: a tangent-space normal texture (x along +u, y toward -v, z out
    of the surface; texel = (n + 1) / 2) and a metallic-roughness texture
    (green = roughness, blue = metallic)."""
    n = 32
    s, c = math.sin(math.radians(PLATE_TILT_DEG)), math.cos(math.radians(PLATE_TILT_DEG))
    enc = lambda v: int(round((v + 1.0) * 0.5 * 255.0))
    normal = [[(enc(0.0), enc(-s if y < n // 2 else s), enc(c))] * n for y in range(n)]
    mr = [[(0, int(round(PLATE_HALVES[x >= n // 2][1] * 255.0)), int(round(PLATE_HALVES[x >= n // 2][0] * 255.0))) for x in range(n)] for _ in range(n)]
    write_png(HERE / "plate_normal.png", n, n, normal)
    write_png(HERE / "plate_mr.png", n, n, mr)
    materials = [{"name": "plate", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 1.0, "roughnessFactor": 1.0, "metallicRoughnessTexture": {"index": 1}}, "normalTexture": {"index": 0}}]
    textures = [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}]
    images = [{"uri": "plate_normal.png"}, {"uri": "plate_mr.png"}]
    with open(HERE / "plate.gltf", "w") as f:
        json.dump(quad_document(materials, textures, images), f, separators=(",", ":"))


def grate():
    """The grate: the 1 m square with an alpha-masked base-colour texture, a
    4 x 4 checker whose top-left cell (u, v < 1/4) is solid and whose
    alternate cells are holes (alpha 0; cutoff 0.5)."""
    n = 32
    img = [[(130, 115, 100, 255 if (x // 8 + y // 8) % 2 == 0 else 0) for x in range(n)] for y in range(n)]
    write_png(HERE / "grate.png", n, n, img)
    materials = [{"name": "grate", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "baseColorTexture": {"index": 0}, "metallicFactor": 0.0, "roughnessFactor": 1.0}, "alphaMode": "MASK", "alphaCutoff": 0.5, "doubleSided": True}]
    with open(HERE / "grate.gltf", "w") as f:
        json.dump(quad_document(materials, [{"source": 0, "sampler": 0}], [{"uri": "grate.png"}]), f, separators=(",", ":"))


def main():
    write_gltf(HERE / "box.gltf", [flat(box_tris(-0.5, 0.5)) + (0,)], [("grey", (0.5, 0.5, 0.5))])
    write_gltf(HERE / "icosphere.gltf", [icosphere(3) + (0,)], [("sea green", (0.2, 0.45, 0.4))])
    house = box_tris(-0.9, 0.9)
    house = [tuple([p[0], 1.6 + (p[1] + 0.9) * 0.7, p[2] * 1.4 - 1.5] for p in t) for t in house]
    write_glb(HERE / "wreck.glb", [flat(hull()) + (0,), flat(house) + (1,)], [("rust", (0.30, 0.14, 0.07)), ("weathered paint", (0.55, 0.55, 0.5))])
    panel()
    plate()
    grate()


def grid_glb(n, path):
    import numpy as np

    c = np.linspace(-5.0, 5.0, n, dtype=np.float32)
    x, z = np.meshgrid(c, c)
    y = 0.2 * np.sin(3.0 * x) * np.cos(2.0 * z)
    pos = np.stack([x, y, z], axis=-1).reshape(-1, 3).astype("<f4")
    nrm = np.zeros_like(pos)
    nrm[:, 1] = 1.0
    i = np.arange(n * n, dtype=np.uint32).reshape(n, n)
    a, b, c2, d = i[:-1, :-1], i[:-1, 1:], i[1:, 1:], i[1:, :-1]
    idx = np.stack([a, d, c2, a, c2, b], axis=-1).reshape(-1).astype("<u4")
    blob = pos.tobytes() + nrm.tobytes() + idx.tobytes()
    doc = {
        "asset": {"version": "2.0", "generator": "undersea scenes/objects/make_objects.py --grid"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "mode": 4}]}],
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": pos.nbytes},
            {"buffer": 0, "byteOffset": pos.nbytes, "byteLength": nrm.nbytes},
            {"buffer": 0, "byteOffset": 2 * pos.nbytes, "byteLength": idx.nbytes},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n * n, "type": "VEC3", "min": pos.min(0).tolist(), "max": pos.max(0).tolist()},
            {"bufferView": 1, "componentType": 5126, "count": n * n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5125, "count": int(idx.size), "type": "SCALAR"},
        ],
    }
    write_glb_document(path, doc, blob)


if __name__ == "__main__":
    import sys

    if len(sys.argv) == 4 and sys.argv[1] == "--grid":
        grid_glb(int(sys.argv[2]), sys.argv[3])
    else:
        main()
