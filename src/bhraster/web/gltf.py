"""A minimal glTF 2.0 binary (.glb) writer: one buffer, one mesh with one primitive per piece.

    g = GlbWriter()
    g.add_primitive(mode, {"POSITION": (N, 3) float32, "_TEMPERATURE": (N,) float32, ...}, indices, extras)
    g.add_image_uri("textures/tex0.png") -> texture index;  g.add_material(...) -> material index
    g.write(path)   # atomic

Attributes are float32 (glTF componentType 5126), indices uint32 (5125). Names starting with "_" are
application-specific attributes (glTF 2.0 §3.7.2.1). Primitive modes: 0 points, 1 lines, 4 triangles.
"""

from __future__ import annotations

import json
import struct

import numpy as np

_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}
FLOAT, UINT = 5126, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


class GlbWriter:
    def __init__(self):
        self.gltf = {"asset": {"version": "2.0", "generator": "bhraster export-scene"},
                     "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [],
                     "buffers": [{"byteLength": 0}], "bufferViews": [], "accessors": []}
        self._blob = bytearray()

    def _accessor(self, data: np.ndarray, target: int, with_bounds: bool = False) -> int:
        data = np.ascontiguousarray(data)
        width = 1 if data.ndim == 1 else data.shape[1]
        while len(self._blob) % 4:
            self._blob += b"\0"
        view = {"buffer": 0, "byteOffset": len(self._blob), "byteLength": data.nbytes, "target": target}
        self._blob += data.tobytes()
        self.gltf["bufferViews"].append(view)
        acc = {"bufferView": len(self.gltf["bufferViews"]) - 1, "byteOffset": 0,
               "componentType": UINT if data.dtype == np.uint32 else FLOAT,
               "count": int(len(data)), "type": _TYPES[width]}
        if with_bounds:  # required for POSITION
            acc["min"] = [float(x) for x in np.atleast_1d(data.min(axis=0))]
            acc["max"] = [float(x) for x in np.atleast_1d(data.max(axis=0))]
        self.gltf["accessors"].append(acc)
        return len(self.gltf["accessors"]) - 1

    def add_primitive(self, mode: int, attributes: dict, indices: np.ndarray | None, extras: dict,
                      material: int | None = None) -> int:
        """One mesh (one node) with one primitive; returns the mesh index."""
        attrs = {}
        for name, a in attributes.items():
            a = np.asarray(a, "<f4")
            attrs[name] = self._accessor(a, ARRAY_BUFFER, with_bounds=(name == "POSITION"))
        prim = {"attributes": attrs, "mode": int(mode)}
        if indices is not None:
            prim["indices"] = self._accessor(np.asarray(indices, "<u4").reshape(-1), ELEMENT_ARRAY_BUFFER)
        if material is not None:
            prim["material"] = material
        self.gltf["meshes"].append({"primitives": [prim], "extras": extras})
        m = len(self.gltf["meshes"]) - 1
        self.gltf["nodes"].append({"mesh": m})
        self.gltf["scenes"][0]["nodes"].append(len(self.gltf["nodes"]) - 1)
        return m

    def add_image_uri(self, uri: str) -> int:
        """An external PNG image with a linear-filtered sampler (u repeats, v clamps, as the renderer's
        sampler); returns the texture index."""
        g = self.gltf
        g.setdefault("images", []).append({"uri": uri, "mimeType": "image/png"})
        if "samplers" not in g:
            g["samplers"] = [{"magFilter": 9729, "minFilter": 9729, "wrapS": 10497, "wrapT": 33071}]
        g.setdefault("textures", []).append({"source": len(g["images"]) - 1, "sampler": 0})
        return len(g["textures"]) - 1

    def add_material(self, color, texture: int | None, double_sided: bool, extras: dict) -> int:
        pbr = {"baseColorFactor": [*map(float, color), 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}
        if texture is not None:
            pbr["baseColorTexture"] = {"index": texture}
        self.gltf.setdefault("materials", []).append(
            {"pbrMetallicRoughness": pbr, "doubleSided": bool(double_sided), "extras": extras})
        return len(self.gltf["materials"]) - 1

    def to_bytes(self) -> bytes:
        while len(self._blob) % 4:
            self._blob += b"\0"
        self.gltf["buffers"][0]["byteLength"] = len(self._blob)
        js = json.dumps(self.gltf, separators=(",", ":")).encode()
        js += b" " * (-len(js) % 4)
        total = 12 + 8 + len(js) + 8 + len(self._blob)
        return b"".join([struct.pack("<III", 0x46546C67, 2, total),
                         struct.pack("<II", len(js), 0x4E4F534A), js,
                         struct.pack("<II", len(self._blob), 0x004E4942), bytes(self._blob)])
