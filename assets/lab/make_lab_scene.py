#!/usr/bin/env python3
"""Writes assets/lab/lab_scene.gltf: ringsim's default lab (room, rail, table, camera stand
and a UR5e made of boxes at its home pose). Standard library only; run from anywhere:

    python3 assets/lab/make_lab_scene.py

Frames: the lab world of configs/arms/ur5e.yaml (z up, floor z = 0, camera at the origin
1.2266 m high looking along +x). glTF is y up, so every node hangs under a root node "lab"
that turns the world into glTF axes (RotX(-90 deg)); load it with
world_from_gltf = RotX(+90 deg) to get world coordinates back.

Arm links: node "link<i>" (i = 0..6) sits at world_from_base * base_from_link_i(home) with
its box in that DH frame, so a renderer can re-pose link i for other joints by moving the
node (ringsim::TransformMesh). The DH table and home joints below are typed in again from
the UR5e's published table, independently of ringsim's C++ kinematics, so that
tests/gltf_scene_test.cc can cross-check the two.
"""
import base64
import json
import math
import os
import struct
import zlib

# --- UR5e standard DH (m, rad) and the lab placement (same numbers as configs/arms/ur5e.yaml)
DH_A = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0]
DH_D = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996]
DH_ALPHA = [math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0]
HOME_DEG = [0, -75, 105, 150, -90, 0]
BASE_IN_WORLD = [3.5593, 0.1333, 0.75]
CAMERA_HEIGHT = 1.2266
TABLE_TOP = 0.75


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def dh(theta, d, a, alpha):
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    return [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
            [0, sa, ca, d], [0, 0, 0, 1]]


def translation(x, y, z):
    return [[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]]


def inverse_rigid(m):
    r = [[m[j][i] for j in range(3)] for i in range(3)]
    t = [-sum(r[i][k] * m[k][3] for k in range(3)) for i in range(3)]
    return [r[0] + [t[0]], r[1] + [t[1]], r[2] + [t[2]], [0, 0, 0, 1]]


def apply(m, p):
    return [sum(m[i][k] * p[k] for k in range(3)) + m[i][3] for i in range(3)]


def sub(a, b): return [a[i] - b[i] for i in range(3)]
def add(a, b): return [a[i] + b[i] for i in range(3)]
def scale(a, s): return [x * s for x in a]
def norm(a): return math.sqrt(sum(x * x for x in a))
def cross(a, b): return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


# --- geometry: lists of (position, uv) and triangles ------------------------------------
class Mesh:
    def __init__(self):
        self.positions, self.uvs, self.indices = [], [], []

    def quad(self, p0, p1, p2, p3, uv_scale=(1.0, 1.0)):
        """Counter-clockwise p0..p3 seen from the front."""
        base = len(self.positions)
        su, sv = uv_scale
        for p, uv in zip((p0, p1, p2, p3), ((0, sv), (su, sv), (su, 0), (0, 0))):
            self.positions.append(p)
            self.uvs.append(uv)
        self.indices += [base, base + 1, base + 2, base, base + 2, base + 3]

    def box(self, lo, hi, inward=False, skip=()):
        x0, y0, z0 = lo
        x1, y1, z1 = hi
        faces = {
            "-x": ([x0, y1, z0], [x0, y0, z0], [x0, y0, z1], [x0, y1, z1]),
            "+x": ([x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]),
            "-y": ([x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]),
            "+y": ([x1, y1, z0], [x0, y1, z0], [x0, y1, z1], [x1, y1, z1]),
            "-z": ([x0, y1, z0], [x1, y1, z0], [x1, y0, z0], [x0, y0, z0]),
            "+z": ([x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]),
        }
        for name, (a, b, c, d) in faces.items():
            if name in skip:
                continue
            if inward:
                self.quad(d, c, b, a)
            else:
                self.quad(a, b, c, d)

    def prism(self, p0, p1, half_width):
        """A square bar of the given half width from p0 to p1 (any direction)."""
        axis = sub(p1, p0)
        length = norm(axis)
        u = scale(axis, 1.0 / length)
        helper = [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0]
        v = cross(u, helper)
        v = scale(v, 1.0 / norm(v))
        w = cross(u, v)
        corners = {}
        for i, s_len in enumerate((0.0, length)):
            for j, s_v in enumerate((-half_width, half_width)):
                for k, s_w in enumerate((-half_width, half_width)):
                    corners[(i, j, k)] = add(add(p0, scale(u, s_len)), add(scale(v, s_v), scale(w, s_w)))
        c = corners
        # Faces, outward (u, v, w is right-handed).
        self.quad(c[(0, 0, 0)], c[(0, 0, 1)], c[(0, 1, 1)], c[(0, 1, 0)])  # start cap, -u
        self.quad(c[(1, 0, 0)], c[(1, 1, 0)], c[(1, 1, 1)], c[(1, 0, 1)])  # end cap, +u
        self.quad(c[(0, 0, 0)], c[(1, 0, 0)], c[(1, 0, 1)], c[(0, 0, 1)])  # -v
        self.quad(c[(0, 1, 0)], c[(0, 1, 1)], c[(1, 1, 1)], c[(1, 1, 0)])  # +v
        self.quad(c[(0, 0, 0)], c[(0, 1, 0)], c[(1, 1, 0)], c[(1, 0, 0)])  # -w
        self.quad(c[(0, 0, 1)], c[(1, 0, 1)], c[(1, 1, 1)], c[(0, 1, 1)])  # +w


def png(width, height, pixel):
    """An 8-bit RGB PNG; pixel(x, y) -> (r, g, b), row 0 at the top."""
    raw = b"".join(b"\x00" + bytes(sum((list(pixel(x, y)) for x in range(width)), []))
                   for y in range(height))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main():
    meshes = {}  # name -> (Mesh, material index, node matrix in world or None)

    floor = Mesh()  # 0.5 m checker tiles: the texture holds 2 x 2 tiles per repeat
    fx0, fx1, fy0, fy1 = -1.5, 8.5, -3.0, 3.0
    floor.quad([fx0, fy0, 0], [fx1, fy0, 0], [fx1, fy1, 0], [fx0, fy1, 0],
               uv_scale=((fx1 - fx0) / 1.0, (fy1 - fy0) / 1.0))
    meshes["floor"] = (floor, 0, None)

    walls = Mesh()  # the room, seen from inside
    walls.box([fx0, fy0, 0.0], [fx1, fy1, 3.0], inward=True, skip=("-z",))
    meshes["walls"] = (walls, 1, None)

    rail = Mesh()  # a low rail along world x under the table's path
    rail.box([0.2, -0.15, 0.0], [8.3, 0.15, 0.06])
    meshes["rail"] = (rail, 4, None)

    table = Mesh()  # the carriage table carrying the arm base (moves with the rail)
    bx, by = BASE_IN_WORLD[0], BASE_IN_WORLD[1]
    table.box([bx - 0.4, by - 0.4, TABLE_TOP - 0.04], [bx + 0.4, by + 0.4, TABLE_TOP])
    for sx in (-1, 1):
        for sy in (-1, 1):
            cx, cy = bx + sx * 0.34, by + sy * 0.34
            table.box([cx - 0.03, cy - 0.03, 0.06], [cx + 0.03, cy + 0.03, TABLE_TOP - 0.04])
    meshes["table"] = (table, 2, None)

    stand = Mesh()  # a pole under the camera, below its field of view's centre
    stand.box([-0.25, -0.03, 0.0], [-0.19, 0.03, CAMERA_HEIGHT - 0.05])
    stand.box([-0.25, -0.2, 0.0], [-0.05, 0.2, 0.02])
    meshes["camera_stand"] = (stand, 5, None)

    # The arm at home: link i's box in link i's DH frame.
    world_from_base = translation(*BASE_IN_WORLD)
    base_from_link = [translation(0, 0, 0)]
    for i in range(6):
        base_from_link.append(matmul(base_from_link[-1],
                                     dh(math.radians(HOME_DEG[i]), DH_D[i], DH_A[i], DH_ALPHA[i])))
    link0 = Mesh()
    link0.box([-0.075, -0.075, 0.0], [0.075, 0.075, 0.09])
    meshes["link0"] = (link0, 3, matmul(world_from_base, base_from_link[0]))
    half_widths = [0.06, 0.055, 0.045, 0.04, 0.04, 0.035]
    for i in range(1, 7):
        link = Mesh()
        # From the previous frame's origin to this one's, both in this frame.
        prev_in_this = apply(inverse_rigid(dh(math.radians(HOME_DEG[i - 1]), DH_D[i - 1], DH_A[i - 1],
                                              DH_ALPHA[i - 1])), [0, 0, 0])
        link.prism(prev_in_this, [0.0, 0.0, 0.0], half_widths[i - 1])
        meshes["link%d" % i] = (link, 3, matmul(world_from_base, base_from_link[i]))

    # --- textures
    checker = png(64, 64, lambda x, y: (200, 200, 200) if ((x // 32) + (y // 32)) % 2 == 0 else (90, 90, 90))
    wood = png(64, 16, lambda x, y: (150 + int(20 * math.sin(x * 0.7 + y * 0.2)), 105, 60))

    # --- assemble glTF
    buffer = bytearray()
    buffer_views, accessors, gl_meshes, nodes = [], [], [], []

    def add_view(data, target):
        while len(buffer) % 4:
            buffer.append(0)
        buffer_views.append({"buffer": 0, "byteOffset": len(buffer), "byteLength": len(data), "target": target})
        buffer.extend(data)
        return len(buffer_views) - 1

    root_children = []
    for name, (mesh, material, matrix) in meshes.items():
        local = mesh.positions  # world coordinates, or the link's DH frame for link nodes
        pos = b"".join(struct.pack("<3f", *p) for p in local)
        uv = b"".join(struct.pack("<2f", *t) for t in mesh.uvs)
        idx = b"".join(struct.pack("<I", i) for i in mesh.indices)
        lo = [min(p[k] for p in local) for k in range(3)]
        hi = [max(p[k] for p in local) for k in range(3)]
        accessors.append({"bufferView": add_view(pos, 34962), "componentType": 5126, "count": len(local),
                          "type": "VEC3", "min": lo, "max": hi})
        accessors.append({"bufferView": add_view(uv, 34962), "componentType": 5126, "count": len(mesh.uvs),
                          "type": "VEC2"})
        accessors.append({"bufferView": add_view(idx, 34963), "componentType": 5125, "count": len(mesh.indices),
                          "type": "SCALAR"})
        gl_meshes.append({"name": name, "primitives": [{
            "attributes": {"POSITION": len(accessors) - 3, "TEXCOORD_0": len(accessors) - 2},
            "indices": len(accessors) - 1, "material": material}]})
        node = {"name": name, "mesh": len(gl_meshes) - 1}
        if matrix is not None:
            node["matrix"] = [matrix[r][c] for c in range(4) for r in range(4)]  # column-major
        nodes.append(node)
        root_children.append(len(nodes) - 1)
    s = math.sqrt(0.5)
    nodes.append({"name": "lab", "rotation": [-s, 0.0, 0.0, s], "children": root_children})

    gltf = {
        "asset": {"version": "2.0", "generator": "ringsim assets/lab/make_lab_scene.py",
                  "copyright": "ringsim project, CC0-1.0"},
        "scene": 0,
        "scenes": [{"name": "lab", "nodes": [len(nodes) - 1]}],
        "nodes": nodes,
        "meshes": gl_meshes,
        "materials": [
            {"name": "floor_checker", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                               "metallicFactor": 0.0, "roughnessFactor": 1.0}},
            {"name": "wall_paint", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.68, 1.0],
                                                            "metallicFactor": 0.0, "roughnessFactor": 1.0}},
            {"name": "table_wood", "pbrMetallicRoughness": {"baseColorTexture": {"index": 1},
                                                            "metallicFactor": 0.0, "roughnessFactor": 0.8}},
            {"name": "arm_grey", "pbrMetallicRoughness": {"baseColorFactor": [0.55, 0.6, 0.65, 1.0],
                                                          "metallicFactor": 0.0, "roughnessFactor": 0.6}},
            {"name": "rail_steel", "pbrMetallicRoughness": {"baseColorFactor": [0.3, 0.3, 0.32, 1.0],
                                                            "metallicFactor": 0.0, "roughnessFactor": 0.5}},
            {"name": "stand_black", "pbrMetallicRoughness": {"baseColorFactor": [0.05, 0.05, 0.05, 1.0],
                                                             "metallicFactor": 0.0, "roughnessFactor": 0.9}},
        ],
        "samplers": [{"wrapS": 10497, "wrapT": 10497}],
        "textures": [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 0}],
        "images": [
            {"name": "checker", "uri": "data:image/png;base64," + base64.b64encode(checker).decode()},
            {"name": "wood", "uri": "data:image/png;base64," + base64.b64encode(wood).decode()},
        ],
        "buffers": [{"byteLength": len(buffer),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(buffer)).decode()}],
        "bufferViews": buffer_views,
        "accessors": accessors,
    }
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "lab_scene.gltf")
    with open(out, "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")
    print("wrote", out, len(buffer), "buffer bytes")


if __name__ == "__main__":
    main()
