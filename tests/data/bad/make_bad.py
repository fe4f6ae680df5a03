#!/usr/bin/env python3
"""Writes the malformed-input corpus of tests/data/bad/ and its manifest.json.

Each case is a small file that `ffd` must refuse cleanly: exit code 1 (3 where docs/cli.md says the request is
well-formed but the result would be invalid), one line on stderr naming the file, the problem and where it is,
no output file, the input unchanged. manifest.json lists, per case, the command to run and what the message must
contain; tests/cli/bad_input_test.cpp runs them all. Placeholders in commands: {file} (the case), {out} (an
output path in a scratch directory that must stay empty), {good_mesh}, {good_stack}, {good_points} (the valid
fixtures in good/). Cases marked "generated" are written by the test itself (level-set grids of the wrong kind,
which need OpenVDB, and a CSG tree too deep to commit).

Usage: python3 tests/data/bad/make_bad.py   (rewrites the corpus next to this script; python3, no modules
beyond the standard library). The outputs are committed; rerun after changing a case.
"""
import io
import json
import math
import os
import struct
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = []

# A unit cube [0,1]^3: 8 vertices, 12 outward triangles. Vertex i has coordinates of bits (x, y, z).
CUBE_V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
_QUADS = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (0, 4, 7, 3), (1, 2, 6, 5)]
CUBE_F = [t for a, b, c, d in _QUADS for t in ((a, b, c), (a, c, d))]


def write(name, data):
    path = os.path.join(HERE, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(path, mode) as f:
        f.write(data)
    assert os.path.getsize(path) < 200_000, name


def case(name, data, command, expect, code=1, category=None, stdout=False, generated=False):
    """Adds a case. expect: substrings the stderr line must contain (the problem and the location)."""
    if not generated:
        write(name, data)
    entry = {"file": name, "command": command, "exit": code, "expect": expect,
             "category": category or name.split("_")[0]}
    if stdout:
        entry["stdout_allowed"] = True  # `check` prints its report (the result) before exiting 3
    if generated:
        entry["generated"] = generated
    CASES.append(entry)


def num(x):
    return repr(float(x)) if not isinstance(x, str) else x


# ---------------------------------------------------------------------------------------------------------
# Meshes

def tris(vertices=CUBE_V, faces=CUBE_F):
    return [[vertices[i] for i in f] for f in faces]


def binary_stl(triangles, count=None, cut=None, extra=b""):
    out = bytearray(b"binary STL from make_bad.py".ljust(80, b" "))
    out += struct.pack("<I", len(triangles) if count is None else count)
    for t in triangles:
        out += struct.pack("<3f", 0, 0, 0)
        for v in t:
            out += struct.pack("<3f", *v)
        out += b"\0\0"
    out += extra
    return bytes(out if cut is None else out[:cut])


def ascii_stl(triangles, name="cube"):
    lines = ["solid " + name]
    for t in triangles:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += ["      vertex %s %s %s" % tuple(num(c) for c in v) for v in t]
        lines += ["    endloop", "  endfacet"]
    lines.append("endsolid " + name)
    return lines


def text(lines):
    return "\n".join(lines) + "\n"


def off(vertices=CUBE_V, faces=CUBE_F, counts=None, header="OFF"):
    lines = [header, counts if counts is not None else "%d %d 0" % (len(vertices), len(faces))]
    lines += [" ".join(num(c) for c in v) for v in vertices]
    lines += ["%d %s" % (len(f), " ".join(str(i) for i in f)) for f in faces]
    return lines


def obj(vertices=CUBE_V, faces=CUBE_F, one_based=True):
    lines = ["# cube from make_bad.py"]
    lines += ["v %s %s %s" % tuple(num(c) for c in v) for v in vertices]
    lines += ["f " + " ".join(str(i + 1) if one_based else str(i) for i in f) for f in faces]
    return lines


def ply_ascii(vertices=CUBE_V, faces=CUBE_F, nv=None, nf=None, vtype="float", itype="int"):
    lines = ["ply", "format ascii 1.0", "element vertex %d" % (len(vertices) if nv is None else nv),
             "property %s x" % vtype, "property %s y" % vtype, "property %s z" % vtype,
             "element face %d" % (len(faces) if nf is None else nf), "property list uchar %s vertex_indices" % itype,
             "end_header"]
    lines += [" ".join(num(c) for c in v) for v in vertices]
    lines += ["%d %s" % (len(f), " ".join(str(i) for i in f)) for f in faces]
    return lines


def ply_binary(vertices=CUBE_V, faces=CUBE_F, nv=None, nf=None, cut=None):
    head = "\n".join(["ply", "format binary_little_endian 1.0", "element vertex %d" % (len(vertices) if nv is None else nv),
                      "property float x", "property float y", "property float z",
                      "element face %d" % (len(faces) if nf is None else nf),
                      "property list uchar int vertex_indices", "end_header"]) + "\n"
    body = bytearray()
    for v in vertices:
        body += struct.pack("<3f", *v)
    for f in faces:
        body += struct.pack("<B", len(f)) + struct.pack("<%di" % len(f), *f)
    data = head.encode() + bytes(body)
    return data if cut is None else data[:cut]


def mesh_cases():
    cube = tris()
    # Binary STL
    case("stl_bin_truncated_header.stl", binary_stl(cube)[:50], "mass {file}",
         ["truncated binary STL", "50 bytes", "84-byte header"])
    full = len(binary_stl(cube))
    case("stl_bin_truncated_mid.stl", binary_stl(cube, cut=84 + 50 * 5 + 20), "mass {file}",
         ["declares 12 triangles", "684 bytes", "has 354 bytes", "triangle 5 is incomplete"])
    case("stl_bin_count_larger.stl", binary_stl(cube, count=100), "mass {file}",
         ["declares 100 triangles", "5084 bytes", "has %d bytes" % full, "triangle 12 is missing"])
    case("stl_bin_count_smaller.stl", binary_stl(cube, count=4), "mass {file}",
         ["declares 4 triangles", "284 bytes", "400 bytes follow the last declared triangle"])
    case("stl_bin_count_huge.stl", binary_stl(cube, count=0xFFFFFFFF), "convert {file} {out}.vdb",
         ["declares 4294967295 triangles", "has %d bytes" % full])
    solid_header = b"solid cube (a binary STL whose header starts like ASCII)".ljust(80, b" ") + binary_stl(cube)[80:]
    case("stl_bin_solid_header_truncated.stl", solid_header[:84 + 50 * 9 + 7], "mass {file}",
         ["binary STL declares 12 triangles", "triangle 9 is incomplete"])
    nan_tris = [list(t) for t in cube]
    nan_tris[3] = [cube[3][0], (float("nan"), 0.0, 1.0), cube[3][2]]
    case("stl_bin_nan.stl", binary_stl(nan_tris), "mass {file}", ["binary STL triangle 3", "non-finite", "vertex 1"])
    inf_tris = [list(t) for t in cube]
    inf_tris[7] = [cube[7][0], cube[7][1], (float("inf"), 0.0, 1.0)]
    case("stl_bin_inf.stl", binary_stl(inf_tris), "warp {file} {out}.stl --stack {good_stack}",
         ["binary STL triangle 7", "non-finite", "vertex 2"])
    case("stl_bin_zero_triangles.stl", binary_stl([]), "mass {file}", ["no faces"])
    flat = [[(0, 0, 0), (1, 0, 0), (2, 0, 0)], [(0, 1, 0), (0, 2, 0), (0, 3, 0)], [(0, 0, 1), (0, 0, 2), (0, 0, 3)]]
    case("stl_bin_zero_area.stl", binary_stl(flat), "mass {file}", ["every face has zero area", "3 degenerate faces"], category="zeroarea")
    case("stl_bin_open.stl", binary_stl(cube[:-1]), "mass {file}", ["not a closed surface", "boundary edge"],
         category="open")
    # ASCII STL
    a = ascii_stl(cube)
    # Lines: 1 solid; facet f occupies lines 2+7f .. 8+7f (facet, outer loop, 3 vertex, endloop, endfacet).
    def drop(lines, f, what):
        i = 1 + 7 * f + {"endloop": 5, "endfacet": 6}[what]
        assert lines[i].strip() == what
        return lines[:i] + lines[i + 1:]
    case("stl_ascii_missing_endloop.stl", text(drop(a, 2, "endloop")), "mass {file}",
         [":21: ", "facet 2", "expected 'vertex' or 'endloop', found 'endfacet'"])
    case("stl_ascii_missing_endfacet.stl", text(drop(a, 4, "endfacet")), "mass {file}",
         [":36: ", "facet 4", "expected 'endfacet', found 'facet'"])
    case("stl_ascii_missing_endsolid.stl", text(a[:-1]), "mass {file}", [":85: ", "without 'endsolid'"])
    b = list(a)
    b[1 + 7 * 6 + 3] = "      vertex 1 0 x1.5"
    case("stl_ascii_bad_number.stl", text(b), "mass {file}", [":47: ", "facet 6", "'x1.5' is not a number"])
    b = list(a)
    b[1 + 7 * 1 + 2] = "      vertex nan 0 0"
    case("stl_ascii_nan.stl", text(b), "mass {file}", [":11: ", "non-finite coordinate 'nan' (facet 1)"])
    b = list(a)
    b[1 + 7 * 9 + 4] = "      vertex 0 -inf 1"
    case("stl_ascii_inf.stl", text(b), "convert {file} {out}.vdb", [":69: ", "non-finite coordinate '-inf' (facet 9)"])
    b = list(a)
    b[1 + 7 * 6 + 3] = "      vertex 1 0 1e999"
    case("stl_ascii_overflow.stl", text(b), "mass {file}", [":47: ", "non-finite coordinate '1e999' (facet 6)"])
    b = a[:1 + 7 * 3 + 4] + a[1 + 7 * 3 + 5:]
    case("stl_ascii_two_vertices.stl", text(b), "mass {file}", [":27: ", "facet 3 has 2 vertices", "triangle"])
    b = list(a)
    b[1 + 7 * 0 + 2] = "      vertex 0 0"
    case("stl_ascii_missing_coordinate.stl", text(b), "mass {file}", [":4: ", "facet 0", "expected 3 coordinates", "found 2"])
    b = list(a)
    b[1 + 7 * 5 + 3] = "      vertx 1 1 1"
    case("stl_ascii_bad_keyword.stl", text(b), "mass {file}", [":40: ", "facet 5", "found 'vertx'"])
    case("stl_ascii_truncated.stl", text(a[:1 + 7 * 8 + 3]), "mass {file}", [":60: ", "ends inside facet 8", "missing 'endloop'"])
    case("stl_ascii_open.stl", text(ascii_stl(cube[1:])), "mass {file}", ["not a closed surface", "boundary edges"],
         category="open")
    # Non-manifold: a cube and a fin triangle on its edge (0,0,0)-(1,0,0): that edge has three faces.
    fin = cube + [[(0, 0, 0), (1, 0, 0), (0.5, -1, -1)]]
    case("stl_ascii_nonmanifold_edge.stl", text(ascii_stl(fin)), "mass {file}", ["non-manifold edge", "(0, 0, 0)"],
         category="nonmanifold")
    case("stl_ascii_zero_area.stl", text(ascii_stl(flat)), "mass {file}", ["every face has zero area"], category="zeroarea")
    case("stl_ascii_no_facets.stl", "solid empty\nendsolid empty\n", "mass {file}", ["no faces"])
    shifted = [[(x + 0.5, y + 0.5, z + 0.5) for x, y, z in t] for t in cube]
    case("stl_ascii_self_intersecting.stl", text(ascii_stl(cube + shifted)), "mass {file}",
         ["self-intersecting", "triangles"], category="nonmanifold")

    # OFF
    o = off()
    case("off_missing_header.off", text(o[1:]), "mass {file}", [":1: ", "missing the OFF header", "found '8'"])
    case("off_bad_header.off", text(["OFFX"] + o[1:]), "mass {file}", [":1: ", "missing the OFF header", "'OFFX'"])
    case("off_4d.off", text(["4OFF"] + o[1:]), "mass {file}", [":1: ", "unsupported OFF variant '4OFF'"])
    case("off_binary.off", text(["OFF BINARY"] + o[1:]), "mass {file}", [":1: ", "binary OFF is not supported"])
    case("off_missing_counts.off", "OFF\n# nothing else\n", "mass {file}", ["ends before the counts line"])
    case("off_counts_not_integer.off", text(off(counts="8 twelve 0")), "mass {file}", [":2: ", "count 'twelve' is not an integer"])
    case("off_negative_count.off", text(off(counts="8 -12 0")), "mass {file}", [":2: ", "negative count -12"])
    case("off_more_vertices_declared.off", text(off(counts="10 12 0")), "mass {file}",
         [":22: ", "file ends after 10 of 12 faces", "counts on line 2"])
    case("off_more_faces_declared.off", text(off(counts="8 13 0")), "mass {file}",
         [":22: ", "file ends after 12 of 13 faces", "counts on line 2"])
    case("off_counts_exceed_file.off", text(off(counts="8 20 0")), "mass {file}",
         [":2: ", "declares 8 vertices and 20 faces", "at least 208 bytes", "only 192 bytes follow"])
    case("off_fewer_faces_declared.off", text(off(counts="8 6 0")), "mass {file}",
         [":17: ", "unexpected data after the 6 faces declared on line 2"])
    case("off_huge_counts.off", text(off(counts="2000000000 2000000000 0")), "mass {file}",
         [":2: ", "declares 2000000000 vertices and 2000000000 faces", "bytes follow"])
    f = [list(t) for t in CUBE_F]
    f[4] = [0, -1, 2]
    case("off_negative_index.off", text(off(faces=f)), "mass {file}", [":15: ", "face 4", "vertex index -1 is negative"])
    f = [list(t) for t in CUBE_F]
    f[9] = [3, 8, 6]
    case("off_index_out_of_range.off", text(off(faces=f)), "mass {file}",
         [":20: ", "face 9", "vertex index 8 is out of range", "8 vertices"])
    v = list(CUBE_V)
    v[5] = ("nan", 0, 1)
    case("off_nan.off", text(off(vertices=v)), "mass {file}", [":8: ", "non-finite coordinate 'nan' (vertex 5)"])
    v = list(CUBE_V)
    v[2] = (1, "inf", 0)
    case("off_inf.off", text(off(vertices=v)), "warp {file} {out}.off --stack {good_stack}",
         [":5: ", "non-finite coordinate 'inf' (vertex 2)"])
    v = list(CUBE_V)
    v[6] = (1, "1,0", 1)
    case("off_bad_number.off", text(off(vertices=v)), "mass {file}", [":9: ", "vertex 6", "'1,0' is not a number"])
    v = list(CUBE_V)
    v[3] = (0, 1)
    case("off_vertex_two_coordinates.off", text(off(vertices=v)), "mass {file}", [":6: ", "vertex 3 has 2 coordinates"])
    b = list(o)
    b[10 + 2] = "2 0 3"
    case("off_face_two_vertices.off", text(b), "mass {file}", [":13: ", "face 2 has 2 vertices"])
    b = list(o)
    b[10 + 7] = "3 0 1"
    case("off_face_short_line.off", text(b), "mass {file}", [":18: ", "face 7 declares 3 vertices but lists 2"])
    # Colours (found by fuzz_mesh_off: CGAL indexed its colour map with a negative index and converted
    # out-of-range doubles to integers).
    b = list(o)
    b[10 + 4] = "3 0 1 5 -7"
    case("off_face_colour_index_negative.off", text(b), "mass {file}", [":15: ", "face 4", "colour-map index '-7' is out of range"])
    b = list(o)
    b[10 + 5] = "3 0 5 4 3e125"
    case("off_face_colour_index_huge.off", text(b), "mass {file}", [":16: ", "face 5", "colour-map index '3e125' is out of range"])
    b = list(o)
    b[10 + 6] = "3 2 3 7 255 0"
    case("off_face_colour_two_values.off", text(b), "mass {file}", [":17: ", "face 6", "a colour has 2 values"])
    b = list(o)
    b[10 + 3] = "3 4 6 7 0.5 0.5 20.5"
    case("off_face_colour_out_of_range.off", text(b), "mass {file}", [":14: ", "face 3", "colour value '20.5' is out of range (fractions 0 to 1)"])
    coloured = off(header="COFF")
    for i in range(8):
        coloured[2 + i] += " 255 0 0"
    cv = list(coloured)
    cv[2 + 4] = "0 0 1 255 256 0"
    case("off_vertex_colour_out_of_range.off", text(cv), "mass {file}", [":7: ", "vertex 4", "colour value '256' is out of range (integers 0 to 255)"])
    cv = list(coloured)
    cv[2 + 1] = "1 0 0 255 0 x"
    case("off_vertex_colour_not_a_number.off", text(cv), "mass {file}", [":4: ", "vertex 1", "'x' is not a number"])
    case("off_open.off", text(off(faces=CUBE_F[:10])), "mass {file}", ["not a closed surface"], category="open")
    # Two cubes sharing the edge (1,1,0)-(1,1,1): four faces on one edge.
    v2 = CUBE_V + [(x + 1, y + 1, z) for x, y, z in CUBE_V]
    f2 = CUBE_F + [tuple(i + 8 for i in t) for t in CUBE_F]
    case("off_nonmanifold_edge.off", text(off(vertices=v2, faces=f2)), "mass {file}", ["non-manifold edge"],
         category="nonmanifold")
    v3 = CUBE_V + [(x + 1, y + 1, z + 1) for x, y, z in CUBE_V]
    case("off_nonmanifold_vertex.off", text(off(vertices=v3, faces=f2)), "mass {file}", ["non-manifold vertex", "(1, 1, 1)"],
         category="nonmanifold")
    case("off_zero_area.off", text(off(vertices=[(0, 0, 0), (1, 1, 1), (2, 2, 2), (3, 3, 3)], faces=[(0, 1, 2), (1, 2, 3), (0, 2, 3)])),
         "mass {file}", ["degenerate"], category="zeroarea")

    # OBJ (line 1 is a comment, vertices on lines 2..9, faces on lines 10..21)
    ob = obj()
    b = list(ob)
    b[1 + 8 + 5] = "f 1 2 9"
    case("obj_missing_vertex.obj", text(b), "mass {file}", [":15: ", "face 5 refers to vertex 9", "8 vertices"])
    b = list(ob)
    b[1 + 8 + 11] = "f -1 -2 -20"
    case("obj_relative_out_of_range.obj", text(b), "mass {file}",
         [":21: ", "face 11", "relative vertex index -20", "8 vertices are defined above it"])
    b = list(ob)
    b[1 + 8 + 0] = "f 0 1 2"
    case("obj_index_zero.obj", text(b), "mass {file}", [":10: ", "face 0", "vertex index 0", "start at 1"])
    b = list(ob)
    b[1 + 4] = "v 1 nan 1"
    case("obj_nan.obj", text(b), "mass {file}", [":6: ", "non-finite coordinate 'nan' (vertex 4)"])
    b = list(ob)
    b[1 + 7] = "v -Infinity 1 1"
    case("obj_inf.obj", text(b), "mass {file}", [":9: ", "non-finite coordinate '-Infinity' (vertex 7)"])
    b = list(ob)
    b[1 + 2] = "v 1 1 zero"
    case("obj_bad_number.obj", text(b), "mass {file}", [":4: ", "vertex 2", "'zero' is not a number"])
    b = list(ob)
    b[1 + 1] = "v 1 0"
    case("obj_vertex_two_coordinates.obj", text(b), "mass {file}", [":3: ", "vertex 1", "has 2 coordinates"])
    b = list(ob)
    b[1 + 8 + 3] = "f 1 a/1 3"
    case("obj_bad_face_token.obj", text(b), "mass {file}", [":13: ", "face 3", "'a/1' is not a vertex index"])
    b = list(ob)
    b[1 + 8 + 6] = "f 1 2"
    case("obj_face_two_vertices.obj", text(b), "mass {file}", [":16: ", "face 6 has 2 vertices"])
    case("obj_no_faces.obj", text(ob[:9]), "mass {file}", ["no faces"])
    b = list(ob)
    b[1 + 8 + 4] = "n 1 2 3"
    case("obj_unknown_statement.obj", text(b), "mass {file}", [":14: ", "OBJ statement 'n' is unknown or not supported"])
    case("obj_polyline.obj", text(ob + ["l 1 2 3"]), "mass {file}", [":22: ", "OBJ statement 'l'"])
    case("obj_open.obj", text(obj(faces=CUBE_F[2:])), "mass {file}", ["not a closed surface"], category="open")

    # PLY (ASCII header: 9 lines; vertices on lines 10..17, faces on 18..29)
    p = ply_ascii()
    case("ply_bad_magic.ply", text(["plx"] + p[1:]), "mass {file}", [":1: ", "not a PLY file"])
    b = list(p)
    b[1] = "format binary_middle_endian 1.0"
    case("ply_bad_format.ply", text(b), "mass {file}", [":2: ", "unsupported PLY format 'binary_middle_endian'"])
    case("ply_comment_before_format.ply", text(p[:1] + ["comment the format line must come first"] + p[1:]), "mass {file}",
         [":2: ", "expected the 'format' line right after 'ply', found 'comment'"])
    b = list(p)
    b[1] = "format ascii 2.0"
    case("ply_bad_version.ply", text(b), "mass {file}", [":2: ", "unsupported PLY version '2.0'"])
    case("ply_missing_end_header.ply", text(p[:8]), "mass {file}", ["ends before 'end_header'"])
    b = list(p)
    b[3] = "property quad x"
    case("ply_unsupported_property.ply", text(b), "mass {file}", [":4: ", "unsupported property type 'quad'"])
    b = list(p)
    b[7] = "property list float int vertex_indices"
    case("ply_list_float_count.ply", text(b), "mass {file}", [":8: ", "list count type 'float' must be an integer type"])
    b = list(p)
    b[2] = "element vertex many"
    case("ply_bad_count.ply", text(b), "mass {file}", [":3: ", "element 'vertex' count 'many'"])
    b = list(p)
    b.insert(4, "element weird 2")
    case("ply_property_before_element.ply", text(["ply", "format ascii 1.0", "property float x"] + p[2:]), "mass {file}",
         [":3: ", "'property' before any 'element'"])
    # CGAL reads coordinates as float or double only (found by fuzz_mesh_ply: an int16 z crashed it).
    case("ply_integer_coordinates.ply", text(ply_ascii(vtype="int")), "mass {file}",
         [":3: ", "vertex property 'x' must be float or double, not an integer type"])
    b = list(p)
    b[5] = "property float w"
    case("ply_no_z.ply", text(b), "mass {file}", [":3: ", "element 'vertex' has no scalar property 'z'"])
    case("ply_more_faces_declared.ply", text(ply_ascii(nf=14)), "mass {file}",
         [":29: ", "file ends after 12 of 14 face elements", "declared on line 7"])
    case("ply_more_vertices_declared.ply", text(ply_ascii(nv=9)), "mass {file}", [":18: ", "vertex 8", "4 values on the line"])
    case("ply_fewer_faces_declared.ply", text(ply_ascii(nf=10)), "mass {file}", [":28: ", "unexpected data after the last declared element"])
    f = [list(t) for t in CUBE_F]
    f[6] = [4, 12, 6]
    case("ply_index_out_of_range.ply", text(ply_ascii(faces=f)), "mass {file}", [":24: ", "face 6", "vertex index 12 is out of range"])
    f = [list(t) for t in CUBE_F]
    f[1] = [0, -3, 2]
    case("ply_negative_index.ply", text(ply_ascii(faces=f)), "mass {file}", [":19: ", "face 1", "vertex index -3 is out of range"])
    v = list(CUBE_V)
    v[6] = (1, 1, "nan")
    case("ply_nan.ply", text(ply_ascii(vertices=v)), "mass {file}", [":16: ", "vertex 6", "non-finite value 'nan'"])
    case("ply_binary_huge_count.ply", ply_binary(nv=1000000000), "mass {file}",
         ["declares 1000000000 vertex, 12 face elements", "only 252 bytes follow"])
    head_len = len(ply_binary()) - 252
    case("ply_binary_truncated.ply", ply_binary(cut=head_len + 8 * 12 + 13 * 7 + 5), "mass {file}", ["data ends inside face 7", "truncated"])
    f = [list(t) for t in CUBE_F]
    f[10] = [1, 2, 99]
    case("ply_binary_index_out_of_range.ply", ply_binary(faces=f), "convert {file} {out}.vdb",
         ["face 10: vertex index 99 is out of range", "8 vertices"])
    case("ply_binary_trailing.ply", ply_binary() + b"\0" * 17, "mass {file}", ["17 bytes follow the last declared element"])

    # Empty files, one per extension
    for ext, cmd in ((".stl", "mass {file}"), (".off", "mass {file}"), (".obj", "mass {file}"), (".ply", "mass {file}"),
                     (".vdb", "mass {file}")):
        case("empty" + ext, "", cmd, ["empty file"] if ext != ".vdb" else ["not a readable VDB file"], category="empty")
    case("empty_implicit.json", "", "mass {file}", ["empty file"], category="empty")
    case("empty_stack.json", "", "check {file}", ["empty file"], category="empty")
    case("empty_points_stack.json", " \n\n", "map {file} {good_points}", ["empty file"], category="empty")
    case("empty_blank.off", "\n\n   \n", "mass {file}", ["no OFF header"], category="empty")


# ---------------------------------------------------------------------------------------------------------
# Stacks (docs/stack-format.md)

def rest_points(origin, axes, degree):
    l, m, n = degree
    pts = []
    for i in range(l + 1):
        for j in range(m + 1):
            for k in range(n + 1):
                pts.append([origin[c] + i / l * axes[0][c] + j / m * axes[1][c] + k / n * axes[2][c] for c in range(3)])
    return pts


def stage(origin=(-1, -1, -1), axes=((3, 0, 0), (0, 3, 0), (0, 0, 3)), degree=(1, 1, 1), points=None, **extra):
    s = {"type": "bernstein", "origin": list(origin), "axes": [list(a) for a in axes], "degree": list(degree)}
    s.update(extra)
    if points is None:
        s["displacements"] = [[0, 0, 0]] * ((degree[0] + 1) * (degree[1] + 1) * (degree[2] + 1))
    else:
        s["control_points"] = points
    return s


def stack_text(stages, **top):
    d = {"format": "ffd-stack", "version": 1, "units": "mm"}
    d.update(top)
    d["stages"] = stages
    # One field per line so messages name distinct lines.
    return json.dumps(d, indent=1) + "\n"


def procedural(type_, **extra):
    """A valid procedural stage (docs/stack-format.md "Procedural stages") with fields replaced or added by extra."""
    own = {"twist": {"angle_degrees": 90}, "bend": {"angle_degrees": 90}, "taper": {"scale": 0.5},
           "stretch": {"factor": 2}}[type_]
    s = {"type": type_, "origin": [0, 0, 0], "axis": [0, 0, 1], "toward": [1, 0, 0], "range": [0, 1]}
    s.update(own)
    s.update(extra)
    return s


def line_of(text, needle):
    """':LINE: ' of the first line holding needle (messages start 'FILE:LINE: ')."""
    return ":%d: " % (text[: text.index(needle)].count("\n") + 1)


def procedural_cases():
    """Malformed procedural stages: each refusal names the field and its line."""
    def bad(name, stage, key, expect):
        t = stack_text([stage])
        case(name, t, "check {file}", expect + [line_of(t, '"%s"' % key)], category="stack")

    bad("stack_twist_parallel_toward.json", procedural("twist", toward=[0, 0, 2]), "toward",
        ["stages[0].toward [0.0, 0.0, 2.0] is parallel to stages[0].axis"])
    bad("stack_bend_zero_axis.json", procedural("bend", axis=[0, 0, 0]), "axis", ["stages[0].axis is the zero vector"])
    bad("stack_taper_range_reversed.json", procedural("taper", range=[2, 1]), "range",
        ["stages[0].range is [2.0, 1.0]: it needs a < b"])
    bad("stack_taper_scale_zero.json", procedural("taper", scale=0), "scale", ["stages[0].scale is 0.0, must be > 0"])
    bad("stack_taper_scale_negative.json", procedural("taper", scale=-1), "scale", ["stages[0].scale is -1.0, must be > 0"])
    bad("stack_stretch_factor_negative.json", procedural("stretch", factor=-2), "factor",
        ["stages[0].factor is -2.0, must be > 0"])
    bad("stack_stretch_volume_smooth_low.json", procedural("stretch", factor=0.3, profile="smooth", preserve_volume=True),
        "factor", ["stages[0].factor is 0.3: with preserve_volume and the smooth profile it must be > 1/3"])
    bad("stack_bend_unknown_profile.json", procedural("bend", profile="cubic"), "profile",
        ["stages[0].profile \"cubic\" is not a profile"])
    bad("stack_taper_unknown_directions.json", procedural("taper", directions="sideways"), "directions",
        ["stages[0].directions \"sideways\" is not a taper direction"])
    bad("stack_stretch_unknown_field.json", procedural("stretch", angle_degrees=30), "angle_degrees",
        ["unknown field stages[0].angle_degrees"])
    bad("stack_bend_angle_huge.json", procedural("bend", angle_degrees=40000), "angle_degrees",
        ["stages[0].angle_degrees is 40000.0, beyond the reader's limit of ±36000 degrees"])
    s = procedural("twist")
    del s["angle_degrees"]
    case("stack_twist_missing_angle.json", stack_text([s]), "check {file}", ["missing field stages[0].angle_degrees"])
    good = stack_text([procedural("twist", angle_degrees=12345)])
    t = good.replace('"angle_degrees": 12345', '"angle_degrees": 1e999', 1)
    assert t != good
    case("stack_twist_angle_overflow.json", t, "check {file}",
         ["stages[0].angle_degrees is not a finite number", "overflows", line_of(t, '"angle_degrees"')])
    t = good.replace('"angle_degrees": 12345', '"angle_degrees": NaN', 1)
    case("stack_twist_angle_nan.json", t, "check {file}", ["invalid JSON", line_of(t, '"angle_degrees"')])
    # Well-formed but not valid: a smooth stretch by 0.2 folds the slab; a bend needs the solid to decide.
    case("stack_stretch_fold.json", stack_text([procedural("stretch", factor=0.2, profile="smooth")]), "check {file}",
         ["not certified valid", "stage 0: fold at (", "stretch_closed_form"], code=3, stdout=True, category="stackresult")
    case("stack_bend_needs_solid.json", stack_text([procedural("bend")]), "check {file}",
         ["not certified valid", "stage 0: undecided", "bend_needs_solid"], code=3, stdout=True, category="stackresult")


def blend(**extra):
    """A valid blend stage (docs/stack-format.md "blend"): a degree (2,2,2) base at rest and two shapes that move its
    middle control point, with fields replaced or added by extra."""
    zero = [[0, 0, 0] for _ in range(27)]
    mouth = [list(p) for p in zero]
    mouth[13] = [0, 0, 0.3]
    brow = [list(p) for p in zero]
    brow[13] = [0.1, 0.25, 0]
    s = {"type": "blend", "origin": [0, 0, 0], "axes": [[10, 0, 0], [0, 4, 0], [0, 0, 2]], "degree": [2, 2, 2],
         "displacements": zero, "shapes": [{"name": "mouth", "displacements": mouth}, {"name": "brow", "displacements": brow}],
         "weights": [0.5, 0.25], "weight_box": [[0, 1], [-0.5, 1]]}
    s.update(extra)
    return s


def line_after(text, anchor, needle, occurrence=1):
    """':LINE: ' of the occurrence-th needle after the first anchor."""
    at = text.index(anchor)
    for _ in range(occurrence):
        at = text.index(needle, at + 1)
    return ":%d: " % (text[:at].count("\n") + 1)


def blend_cases():
    """Malformed blend stages: each refusal names the field and its line; a weight box that folds exits 3."""
    s = blend()
    s["shapes"][0]["displacements"] = s["shapes"][0]["displacements"][:26]
    t = stack_text([s])
    case("stack_blend_shape_count.json", t, "check {file}",
         ["stages[0].shapes[0].displacements has 26 entries, expected 27 for degree [2,2,2]",
          line_after(t, '"shapes"', '"displacements"')], category="stack")
    t = stack_text([blend(weights=[0.5])])
    case("stack_blend_weights_count.json", t, "check {file}",
         ["stages[0].weights has 1 entries, expected 2 (one per shape)", line_of(t, '"weights"')], category="stack")
    good = stack_text([blend(weights=[0.5, 12345])])
    t = good.replace("12345", "1e999", 1)
    assert t != good
    case("stack_blend_weight_overflow.json", t, "check {file}",
         ["stages[0].weights[1] is not a finite number", line_of(t, "1e999")], category="stack")
    t = stack_text([blend(weight_box=[[0, 1]])])
    case("stack_blend_box_length.json", t, "check {file}",
         ["stages[0].weight_box has 1 entries, expected 2 (one [lo, hi] per shape)", line_of(t, '"weight_box"')],
         category="stack")
    t = stack_text([blend(weight_box=[[0, 1], [1, 0.5]])])
    case("stack_blend_box_reversed.json", t, "check {file}",
         ["stages[0].weight_box[1] has lo 1 > hi 0.5", line_after(t, '"weight_box"', "[", 3)], category="stack")
    t = stack_text([blend(weight_box=[[0, 1], [0.5]])])
    case("stack_blend_box_not_interval.json", t, "check {file}",
         ["stages[0].weight_box[1] must be an interval [lo, hi] of 2 numbers", line_after(t, '"weight_box"', "[", 3)],
         category="stack")
    # Well-formed but not valid: the mouth shape pushed far enough folds the lattice inside the weight box.
    s = blend(weights=[0.1, 0], weight_box=[[0, 1], [0, 0]])
    s["shapes"][0]["displacements"][13] = [0, 0, 6]
    case("stack_blend_box_fold.json", stack_text([s]), "check {file}",
         ["not certified valid", "stage 0: fold at (", "blend_weight_box"], code=3, stdout=True, category="stackresult")
def sbe(**extra):
    """A valid shape_by_example stage (docs/stack-format.md "shape_by_example"): a degree (1,1,1) unit box, examples at
    bend 0 (rest) and 90 (the top face sheared by 0.2), fields replaced or added by extra."""
    rest = [[0, 0, 0] for _ in range(8)]
    sheared = [[0.2, 0, 0] if k % 2 == 1 else [0, 0, 0] for k in range(8)]
    s = {"type": "shape_by_example", "name": "elbow_fix", "origin": [0, 0, 0], "axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
         "degree": [1, 1, 1], "parameters": ["bend"],
         "examples": [{"at": [0.0], "displacements": rest}, {"at": [90.0], "displacements": sheared}],
         "at": [45.0]}
    s.update(extra)
    return s


def sbe_cases():
    """Malformed shape_by_example stages: each refusal names the field and its line; a parameter box that folds
    exits 3."""
    s = sbe()
    s["examples"][1]["origin"] = [0, 0, 0.5]
    s["examples"][1]["axes"] = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    s["examples"][1]["degree"] = [1, 1, 1]
    t = stack_text([s])
    case("stack_sbe_frame_differs.json", t, "check {file}",
         ["stages[0].examples[1].origin differs from the stage's origin", line_after(t, '"examples"', '"origin"')],
         category="stack")
    s = sbe()
    s["examples"][1]["at"] = [0.0]
    t = stack_text([s])
    case("stack_sbe_same_point.json", t, "check {file}",
         ["example 0 and example 1 are at the same point", "radial basis system would be singular",
          line_of(t, '"examples"')], category="stack")
    t = stack_text([sbe(pseudo_examples=[{"at": [45.0], "weights": [0.5, 0.6]}])])
    case("stack_sbe_pseudo_sum.json", t, "check {file}",
         ["pseudo-example 0's weights sum to 1.1", line_of(t, '"pseudo_examples"')], category="stack")
    t = stack_text([sbe(pseudo_examples=[{"at": [45.0], "weights": [1.0]}])])
    case("stack_sbe_pseudo_count.json", t, "check {file}",
         ["stages[0].pseudo_examples[0].weights has 1 entries, expected 2 (one per example)",
          line_of(t, '"weights"')], category="stack")
    t = stack_text([sbe(at=[45.0, 1.0])])
    case("stack_sbe_at_count.json", t, "check {file}",
         ["stages[0].at has 2 entries, expected 1 (one per parameter)", ":%d: " % (t[: t.rindex('"at"')].count("\n") + 1)],
         category="stack")
    t = stack_text([sbe(parameters=["bend", "bend"], at=[1, 2])])
    case("stack_sbe_parameter_repeated.json", t, "check {file}",
         ["stages[0].parameters[1] repeats the name \"bend\""], category="stack")
    s = sbe()
    s["examples"][1]["displacements"] = s["examples"][1]["displacements"][:7]
    t = stack_text([s])
    case("stack_sbe_net_count.json", t, "check {file}",
         ["stages[0].examples[1].displacements has 7 entries, expected 8 for degree [1,1,1]"], category="stack")
    t = stack_text([sbe(parameter_box=[[90, 0]])])
    case("stack_sbe_box_reversed.json", t, "check {file}",
         ["stages[0].parameter_box[0] has lo 90 > hi 0"], category="stack")
    # Well-formed but not valid: the second example pushes the x = 1 face back past the x = 0 face, and the box
    # reaches it.
    s = sbe(parameter_box=[[0, 90]], at=[10.0])
    s["examples"][1]["displacements"] = [[-2, 0, 0] if k >= 4 else [0, 0, 0] for k in range(8)]
    case("stack_sbe_box_fold.json", stack_text([s]), "check {file}",
         ["not certified valid", "stage 0 (\"elbow_fix\"): fold at (", "parameter_box"], code=3, stdout=True, category="stackresult")


def skin(method="linear", bones=None, **weights):
    """A valid skin stage (docs/stack-format.md "skin"): the format page's elbow, weight fields replaced by weights."""
    if bones is None:
        bones = [{"name": "upper", "rotation_degrees": 0, "axis": [0, 0, 1], "pivot": [0, 0, 0], "translation": [0, 0, 0]},
                 {"name": "lower", "rotation_degrees": 90, "axis": [0, 0, 1], "pivot": [0, 0, 0], "translation": [0, 0, 0]}]
    w = {"type": "axis", "origin": [0, 0, 0], "axis": [1, 0, 0], "range": [-0.5, 0.5], "profile": "linear"}
    w.update(weights)
    return {"type": "skin", "name": "elbow", "method": method, "bones": bones, "weights": w}


def skin_lattice(method="linear", rows=None, **weights):
    """A valid skin stage with a lattice weight field of degree (1, 1, 2) over the format page's two bones; rows
    replaces control points' values by index."""
    st = skin(method=method)
    values = [[1.0, 0.0] if p % 2 == 0 else [0.0, 1.0] for p in range(12)]
    for p, row in (rows or {}).items():
        values[p] = row
    w = {"type": "lattice", "origin": [-1, -0.5, -0.5], "axes": [[2, 0, 0], [0, 1, 0], [0, 0, 1]], "degree": [1, 1, 2],
         "values": values}
    w.update(weights)
    st["weights"] = w
    return st


def skin_cases():
    """Malformed skin stages: each refusal names the field and its line."""
    def line_after(text, first, needle):
        """line_of for the first needle after the first occurrence of first."""
        at = text.index(needle, text.index(first))
        return ":%d: " % (text[:at].count("\n") + 1)

    def bad(name, stage, expect, where):
        t = stack_text([stage])
        case(name, t, "check {file}", expect + [where(t)], category="stack")

    bad("stack_skin_unknown_method.json", skin(method="cubic"), ["stages[0].method \"cubic\" is not a skinning method"],
        lambda t: line_of(t, '"method"'))
    bad("stack_skin_weights_unknown_type.json", skin(type="spline"),
        ["stages[0].weights.type \"spline\" is not a weight field"], lambda t: line_after(t, '"weights"', '"type"'))
    bad("stack_skin_weights_zero_axis.json", skin(axis=[0, 0, 0]), ["stages[0].weights.axis is the zero vector"],
        lambda t: line_after(t, '"weights"', '"axis": ['))
    bad("stack_skin_weights_range_reversed.json", skin(range=[0.5, -0.5]),
        ["stages[0].weights.range is [0.5, -0.5]: it needs a < b"], lambda t: line_after(t, '"weights"', '"range"'))
    bad("stack_skin_weights_range_empty.json", skin(range=[0.5, 0.5]),
        ["stages[0].weights.range is [0.5, 0.5]: it needs a < b"], lambda t: line_after(t, '"weights"', '"range"'))
    three = skin()["bones"] + [{"rotation_degrees": 10, "axis": [0, 0, 1]}]
    bad("stack_skin_three_bones.json", skin(bones=three),
        ["stages[0].bones has 3 bones; \"axis\" weights blend exactly 2"], lambda t: line_of(t, '"bones"'))
    bad("stack_skin_one_bone.json", skin(bones=skin()["bones"][:1]),
        ["stages[0].bones has 1 bones; \"axis\" weights blend exactly 2"], lambda t: line_of(t, '"bones"'))
    zero = skin()["bones"]
    zero[1]["axis"] = [0, 0, 0]
    bad("stack_skin_bone_zero_axis.json", skin(bones=zero), ["stages[0].bones[1].axis is the zero vector"],
        lambda t: line_after(t, '"lower"', '"axis"'))
    bad("stack_skin_weights_unknown_profile.json", skin(profile="cubic"),
        ["stages[0].weights.profile \"cubic\" is not a profile"], lambda t: line_of(t, '"profile"'))
    # The lattice weight field: each refusal names the field, the control point and the line.
    def row_line(t, p):
        """The line of values[p]'s opening bracket."""
        at = t.index('"values"')
        for _ in range(p + 2):
            at = t.index("[", at + 1)
        return ":%d: " % (t[:at].count("\n") + 1)

    bad("stack_skin_lattice_sum.json", skin_lattice(rows={4: [0.625, 0.5]}),
        ["stages[0].weights.values[4] sums to 1.125: the weights at control point (i, j, k) = (0, 1, 1) must sum to 1"],
        lambda t: row_line(t, 4))
    bad("stack_skin_lattice_negative.json", skin_lattice(rows={5: [1.25, -0.25]}),
        ["stages[0].weights.values[5][1] is -0.25: bone 1's weight at control point (i, j, k) = (0, 1, 2) is negative"],
        lambda t: line_of(t, "-0.25"))
    bad("stack_skin_lattice_bone_count.json", skin_lattice(rows={2: [0.5, 0.25, 0.25]}),
        ["stages[0].weights.values[2] (control point (i, j, k) = (0, 0, 2)) has 3 weights, expected 2 (one per bone of "
         "stages[0].bones)"], lambda t: row_line(t, 2))
    short = skin_lattice()
    short["weights"]["values"] = short["weights"]["values"][:11]
    bad("stack_skin_lattice_count.json", short,
        ["stages[0].weights.values has 11 entries, expected 12 (one per control point) for degree [1,1,2]"],
        lambda t: line_of(t, '"values"'))
    bad("stack_skin_lattice_degenerate.json", skin_lattice(axes=[[1, 0, 0], [2, 0, 0], [0, 0, 1]]),
        ["stages[0].weights has a degenerate frame"], lambda t: line_of(t, '"axes"'))
    bad("stack_skin_lattice_degree.json", skin_lattice(degree=[1, 12, 2]),
        ["stages[0].weights.degree[1] is 12, must be between 1 and 11"], lambda t: line_of(t, "12"))
    t = stack_text([skin_lattice(rows={7: [0.0, "NUMBER"]})]).replace('"NUMBER"', "1e999")
    case("stack_skin_lattice_nonfinite.json", t, "check {file}",
         ["stages[0].weights.values[7][1] is not a finite number", line_of(t, "1e999")], category="stack")
    # Well-formed, a boundary that is not one bone's: the certificate needs the solid.
    case("stack_skin_lattice_needs_solid.json", stack_text([skin_lattice()]), "check {file}",
         ["not certified valid", "stage 0 (\"elbow\"): undecided", "skin_needs_solid"], code=3, stdout=True,
         category="stackresult")
    good = stack_text([skin()])
    t = good.replace('"rotation_degrees": 90', '"rotation_degrees": 1e999', 1)
    assert t != good
    case("stack_skin_angle_overflow.json", t, "check {file}",
         ["stages[0].bones[1].rotation_degrees is not a finite number", line_of(t, '1e999')], category="stack")
    t = good.replace('-0.5,', '-1e999,', 1)
    assert t != good
    case("stack_skin_range_overflow.json", t, "check {file}",
         ["stages[0].weights.range[0] is not a finite number", line_of(t, '-1e999')], category="stack")
    # Well-formed but not decided alone: a skin's certificate needs the solid.
    case("stack_skin_needs_solid.json", good, "check {file}",
         ["not certified valid", "stage 0 (\"elbow\"): undecided", "skin_needs_solid"], code=3, stdout=True, category="stackresult")


def stack_cases():
    good = stack_text([stage()])
    write("good/stack.json", good)
    write("good/cube.off", text(off()))
    write("good/points.txt", "0.5 0.5 0.5\n0 0 0\n1, 1, 1\n")
    # Valid files in the forms real exporters write: CRLF line ends, comments, COFF colours, PLY comments.
    write("good/cube_crlf.stl", text(ascii_stl(tris())).replace("\n", "\r\n"))
    write("good/cube_colours.off", text(["COFF", "# a comment", "8 12 0"] + ["%s 255 0 0 255" % " ".join(num(c) for c in v) for v in CUBE_V] +
                                     ["3 %d %d %d 0.5 0.5 0.5" % f for f in CUBE_F]))
    write("good/cube.ply", text(ply_ascii()[:2] + ["comment made by make_bad.py", "obj_info cube"] + ply_ascii()[2:]))
    write("good/cube_bin.ply", ply_binary())

    s = stage()
    s["displacements"] = s["displacements"][:7]
    case("stack_wrong_count.json", stack_text([s]), "check {file}", ["stages[0].displacements has 7 entries, expected 8", ":"])
    s = stage(degree=(12, 12, 12))
    s["displacements"] = [[0, 0, 0]] * 5
    case("stack_huge_degree_short_array.json", stack_text([s]), "check {file}",
         ["stages[0].displacements has 5 entries, expected 2197 for degree [12,12,12]"])
    s = stage()
    s["displacements"][3] = [0, 0]
    case("stack_point_two_coordinates.json", stack_text([s]), "map {file} {good_points}", ["stages[0].displacements[3] has 2 entries"])
    t = good.replace('"displacements": [\n    [\n     0,', '"displacements": [\n    [\n     1e999,', 1)
    assert t != good
    case("stack_overflow_number.json", t, "check {file}", ["stages[0].displacements[0][0] is not a finite number", "overflows"])
    t = good.replace('"origin": [\n    -1,', '"origin": [\n    NaN,', 1)
    assert t != good
    case("stack_nan_literal.json", t, "check {file}", ["invalid JSON"])
    case("stack_zero_axis.json", stack_text([stage(axes=((3, 0, 0), (0, 0, 0), (0, 0, 3)))]), "check {file}",
         ["stages[0] has a degenerate frame", "|det [S T U]| = 0"])
    case("stack_parallel_axes.json", stack_text([stage(axes=((3, 0, 0), (0, 3, 0), (3, 3, 0)))]), "warp {good_mesh} {out}.stl --stack {file}",
         ["stages[0] has a degenerate frame"])
    s = stage()
    s["axes"] = s["axes"][:2]
    case("stack_two_axes.json", stack_text([s]), "check {file}", ["stages[0].axes has 2 entries, expected 3"])
    s = stage()
    s["type"] = "wibble"
    case("stack_unknown_type.json", stack_text([s]), "check {file}", ["stages[0].type \"wibble\" is not a stage type"])
    case("stack_degree_zero.json", stack_text([stage(degree=(1, 0, 1))]), "check {file}", ["stages[0].degree[1] is 0, must be between 1 and 12"])
    case("stack_degree_13.json", stack_text([stage(degree=(13, 1, 1))]), "check {file}", ["stages[0].degree[0] is 13, must be between 1 and 12"])
    s = stage()
    s["degree"] = [1, 1, 1000000000]
    case("stack_degree_huge.json", stack_text([s]), "map {file} {good_points}", ["stages[0].degree[2] is 1000000000, must be between 1 and 12"])
    s = stage()
    s["degree"] = [1, -2, 1]
    case("stack_degree_negative.json", stack_text([s]), "check {file}", ["stages[0].degree[1] is -2"])
    s = stage()
    s["degree"] = [1, 1.5, 1]
    case("stack_degree_not_integer.json", stack_text([s]), "check {file}", ["stages[0].degree[1] must be an integer"])
    t = good.replace('"version": 1,', '"version": 1,\n "units": "inch",', 1)
    case("stack_duplicate_key.json", t, "check {file}", [":5: ", "duplicate field units"])
    case("stack_unknown_field.json", stack_text([stage(colour="red")]), "check {file}", ["unknown field stages[0].colour"])
    case("stack_unknown_top_field.json", stack_text([stage()], author="x"), "check {file}", ["unknown field author"])
    case("stack_wrong_version.json", stack_text([stage()], version=2), "check {file}", [":3: ", "version 2 is not supported"])
    case("stack_wrong_format.json", stack_text([stage()], format="ffd-lattice"), "check {file}", [":2: ", "format is \"ffd-lattice\""])
    case("stack_missing_stages.json", '{"format": "ffd-stack", "version": 1}\n', "check {file}", ["missing field stages"])
    case("stack_not_object.json", "[1, 2, 3]\n", "check {file}", ["top level must be a JSON object"])
    case("stack_truncated.json", good[: len(good) // 2], "check {file}", ["invalid JSON"])
    s = stage()
    s["control_points"] = rest_points((-1, -1, -1), ((3, 0, 0), (0, 3, 0), (0, 0, 3)), (1, 1, 1))
    case("stack_points_and_displacements.json", stack_text([s]), "check {file}", ["has both control_points and displacements"])
    s = stage()
    s["origin"] = ["0", 0, 0]
    case("stack_string_number.json", stack_text([s]), "check {file}", ["stages[0].origin[0] must be a number, not a string"])
    deep = 30000
    case("stack_deep_nesting.json", '{"format": "ffd-stack", "version": 1, "stages": ' + "[" * deep + "]" * deep + "}\n",
         "check {file}", ["nests deeper than 16 levels"], category="stackguard")
    many = json.dumps({"format": "ffd-stack", "version": 1, "stages": [stage()] * 257}, separators=(",", ":"))
    case("stack_too_many_stages.json", many + "\n", "map {file} {good_points}", ["stages has 257 entries", "limit of 256"],
         category="stackguard")
    # A fold: the middle layer of a degree-2 lattice pushed past the far face.
    pts = rest_points((-1, -1, -1), ((3, 0, 0), (0, 3, 0), (0, 0, 3)), (2, 1, 1))
    for idx in range(4, 8):
        pts[idx][0] += 6
    case("stack_fold.json", stack_text([stage(degree=(2, 1, 1), points=pts)]), "check {file}", ["not certified valid", "stage 0: fold at ("],
         code=3, stdout=True, category="stackresult")
    CASES.append({"file": "stack_fold.json", "command": "warp {good_mesh} {out}.stl --stack {file}", "exit": 3,
                  "expect": ["not certified valid", "fold at ("], "category": "stackresult"})
    # A global lattice (its boundary moves) whose box does not enclose the unit cube.
    pts = rest_points((0.25, 0.25, 0.25), ((0.5, 0, 0), (0, 0.5, 0), (0, 0, 0.5)), (1, 1, 1))
    for p in pts:
        p[0] = 0.25 + (p[0] - 0.25) * 1.2
    case("stack_global_too_small.json",
         stack_text([stage(origin=(0.25, 0.25, 0.25), axes=((0.5, 0, 0), (0, 0.5, 0), (0, 0, 0.5)), points=pts)]),
         "warp {good_mesh} {out}.stl --stack {file}", ["the solid crosses the box of global stage 0"], code=3,
         category="stackresult")
    CASES.append({"file": "stack_global_too_small.json", "command": "check {file} --solid {good_mesh}", "exit": 3,
                  "expect": ["the solid crosses the box of global stage 0", "a point of the solid's image at ("],
                  "category": "stackresult", "stdout_allowed": True})


def points_cases():
    case("points_bad_number.txt", "0 0 0\n1 2 x\n", "map {good_stack} {file}", [":2: ", "coordinate 3 ('x') is not a number"])
    case("points_two_coordinates.txt", "0 0 0\n1 1 1\n# c\n1 2\n", "map {good_stack} {file}", [":4: ", "expected 3 coordinates", "found 2"])
    case("points_nan.txt", "nan 0 0\n", "map {good_stack} {file}", [":1: ", "coordinate 1 ('nan') is not a finite number"])
    case("points_inf.txt", "0 0 0\n0 inf 0\n", "classify {good_mesh} {file}", [":2: ", "coordinate 2 ('inf')"])
    case("points_overflow.txt", "0 0 1e400\n", "map {good_stack} {file}", [":1: ", "out of range"])
    case("points_four.txt", "0 0 0 0\n", "map {good_stack} {file}", [":1: ", "more than 3 coordinates"])
    case("points_trailing_comma.txt", "0, 0, 0,\n", "map {good_stack} {file}", [":1: ", "',' at the end of the line"])
    # Pairs files of `lattice drag --pairs` (the points syntax, six numbers a line); good_stack's box is [-1, 2]^3.
    drag = "lattice drag {good_stack} --pairs {file} -o {out}.json"
    case("pairs_five.txt", "0 0 0 0.1 0 0\n0 0 0 0 0\n", drag, [":2: ", "expected 6 coordinates", "found 5"], category="points")
    case("pairs_seven.txt", "0 0 0 0.1 0 0 0\n", drag, [":1: ", "more than 6 coordinates"], category="points")
    case("pairs_nan.txt", "# from to\n0 0 0 nan 0 0\n", drag, [":2: ", "coordinate 4 ('nan') is not a finite number"], category="points")
    case("pairs_empty.txt", "# nothing here\n\n", drag, ["no pair of points"], category="points")
    case("pairs_outside.txt", "0 0 0 0.1 0 0\n\n5 5 5 5 5 6\n", drag, [":3: ", "lies outside stage 0's box"], category="points")


def implicit_cases():
    def doc(solid, **top):
        d = {"format": "ffd-implicit", "version": 1}
        d.update(top)
        d["solid"] = solid
        return json.dumps(d, indent=1) + "\n"
    case("implicit_unknown_primitive.json", doc({"type": "cone", "radius": 1}), "mass {file}",
         [":5: ", "solid.type \"cone\" is not a known primitive"])
    case("implicit_negative_radius.json", doc({"type": "sphere", "radius": -2}), "mass {file}", ["solid (sphere)", "radius"])
    case("implicit_zero_half_extent.json", doc({"type": "box", "half_extents": [1, 0, 1]}), "mass {file}", ["solid (box)"])
    case("implicit_missing_field.json", doc({"type": "cylinder", "radius": 1}), "mass {file}", ["missing field solid.half_height"])
    case("implicit_unknown_field.json", doc({"type": "sphere", "radius": 1, "center": [0, 0, 0]}), "mass {file}",
         ["unknown field solid.center"])
    case("implicit_bad_field_type.json", doc({"type": "sphere", "radius": "5"}), "mass {file}", ["solid.radius must be a number, not a string"])
    case("implicit_wrong_format.json", doc({"type": "sphere", "radius": 1}, format="ffd-stack"), "mass {file}",
         ["format is \"ffd-stack\"", "pass it with --stack"])
    case("implicit_wrong_version.json", doc({"type": "sphere", "radius": 1}, version=7), "mass {file}", ["version 7 is not supported"])
    case("implicit_empty_children.json", doc({"type": "union", "children": []}), "mass {file}", ["solid.children must be a non-empty array"])
    case("implicit_nested_unknown.json",
         doc({"type": "difference", "children": [{"type": "sphere", "radius": 2}, {"type": "union", "children": [
             {"type": "box", "half_extents": [1, 1, 1]}, {"type": "blob"}]}]}),
         "convert {file} {out}.vdb", ["solid.children[1].children[1].type \"blob\""])
    case("implicit_zero_rotation_axis.json", doc({"type": "sphere", "radius": 1, "rotate": {"axis": [0, 0, 0], "degrees": 30}}),
         "mass {file}", ["solid.rotate.axis must not be the zero vector"])
    case("implicit_duplicate_key.json", '{"format": "ffd-implicit", "version": 1,\n "solid": {"type": "sphere",\n "radius": 1, "radius": 2}}\n',
         "mass {file}", [":3: ", "duplicate field solid.radius"])
    case("implicit_not_object.json", '"sphere"\n', "mass {file}", ["top level must be a JSON object"])
    case("implicit_deep_nesting.json", None, "mass {file}", ["nests deeper than 65536 levels", "32768 CSG operations"], category="implicitguard",
         generated="deep_csg")


def amf(vertices=CUBE_V, faces=CUBE_F, unit="millimeter"):
    """A cube as OpenSCAD writes AMF, but one vertex and one triangle per line: vertex i on line 6 + i (list index
    5 + i), triangle t on line 16 + t (list index 15 + t; with the default 8 vertices)."""
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', '<amf unit="%s">' % unit, ' <object id="0">', '  <mesh>', '   <vertices>']
    lines += ["    <vertex><coordinates><x>%s</x><y>%s</y><z>%s</z></coordinates></vertex>" % tuple(num(c) for c in v)
              for v in vertices]
    lines += ["   </vertices>", "   <volume>"]
    lines += ["    <triangle><v1>%d</v1><v2>%d</v2><v3>%d</v3></triangle>" % tuple(f) for f in faces]
    lines += ["   </volume>", "  </mesh>", " </object>", "</amf>"]
    return lines


def amf_cases():
    """AMF (io/mesh/src/read_amf.cpp): expat's line numbers; vertices and triangles 0-based per object."""
    a = amf()
    b = list(a)
    b[5 + 2] = "    <vertex><coordinates><y>1</y><z>0</z></coordinates></vertex>"
    case("amf_missing_x.amf", text(b), "mass {file}", [":8: ", "object 0, vertex 2 has no <x> coordinate"])
    b = list(a)
    b[15 + 5] = "    <triangle><v1>1</v1><v2>2</v2><v3>8</v3></triangle>"
    case("amf_index_out_of_range.amf", text(b), "mass {file}",
         [":21: ", "object 0, triangle 5: <v3> 8 is out of range", "8 vertices"])
    b = list(a)
    b[5 + 4] = "    <vertex><coordinates><x>0</x><y>nan</y><z>1</z></coordinates></vertex>"
    case("amf_nan.amf", text(b), "mass {file}", [":10: ", "object 0, vertex 4: non-finite coordinate <y> 'nan'"])
    b = list(a)
    b[5 + 6] = "    <vertex><coordinates><x>1</x><y>1</y><z>1e999</z></coordinates></vertex>"
    case("amf_overflow.amf", text(b), "warp {file} {out}.stl --stack {good_stack}", [":12: ", "vertex 6: non-finite coordinate <z> '1e999'"])
    b = list(a)
    b[5 + 1] = "    <vertex><coordinates><x>1,5</x><y>0</y><z>0</z></coordinates></vertex>"
    case("amf_not_a_number.amf", text(b), "mass {file}", [":7: ", "vertex 1: <x> '1,5' is not a number"])
    b = list(a)
    b[15 + 2] = "    <triangle><v1>3</v1><v2>-1</v2><v3>2</v3></triangle>"
    case("amf_negative_index.amf", text(b), "mass {file}", [":18: ", "triangle 2: <v2> -1 is negative"])
    b = list(a)
    b[15 + 7] = "    <triangle><v1>3</v1><v3>2</v3></triangle>"
    case("amf_triangle_two_indices.amf", text(b), "mass {file}", [":23: ", "triangle 7 has no <v2>"])
    full = text(a)
    cut = full.index("<triangle><v1>", full.index("<triangle>") + 600)
    case("amf_truncated.amf", full[:cut + 20], "mass {file}", ["malformed XML", "truncated"])
    b = list(a)
    b[15 + 3] = "    <triangle><v1>0</v1><v2>1</v2><v3>2</v3>"
    case("amf_unclosed_triangle.amf", text(b), "mass {file}", [":20: ", "<triangle> must be inside <volume>, not inside <triangle>"])
    b = list(a)
    b[15 + 3] = "    <triangle><v1>0</v1><v2>1</v2><v3>2</v3></triangel>"
    case("amf_mismatched_tag.amf", text(b), "mass {file}", [":19: ", "malformed XML: mismatched tag"])
    case("amf_no_triangles.amf", text(amf(faces=[])), "mass {file}", ["no triangles", "8 vertices"])
    b = a[:-1] + [' <constellation id="1"><instance objectid="0"><deltax>5</deltax></instance></constellation>', "</amf>"]
    case("amf_constellation.amf", text(b), "mass {file}", ["constellations", "not read"])
    b = ['<?xml version="1.0"?>', '<model unit="millimeter">', "</model>"]
    case("amf_wrong_root.amf", text(b), "mass {file}", [":2: ", "the root element is <model>, not <amf>"])
    b = [a[0], '<!DOCTYPE amf [<!ENTITY e "1">]>'] + a[1:]
    case("amf_doctype.amf", text(b), "mass {file}", [":2: ", "DOCTYPE"])
    case("amf_open.amf", text(amf(faces=CUBE_F[:-1])), "mass {file}", ["not a closed surface", "boundary edge"],
         category="open")
    # OpenSCAD writes uncompressed AMF; the zip form (one .amf member) is refused with what to do.
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr(zipfile.ZipInfo("cube.amf", date_time=(2024, 1, 1, 0, 0, 0)), text(a))
    case("amf_compressed.amf", buf.getvalue(), "mass {file}", ["compressed AMF", "'cube.amf'", "unzip it"])


def sniff_cases():
    """Mesh files are read by their content (docs/design.md section 6): what no mesh format explains is refused
    saying what the first bytes look like; a damaged file of another format gets that format's message."""
    case("sniff_text.stl", "This is a parts list, not a mesh.\n" + "bolt M4 x 12, 4 pieces\n" * 6, "mass {file}",
         ["no mesh format read here", "begins with text 'This is a parts list, not a mesh. bolt M...'"])
    case("sniff_binary.obj", bytes(range(0, 64)) * 4, "mass {file}",
         ["no mesh format read here", "the bytes 00 01 02 03 04 05 06 07 ..."])
    case("sniff_gzip.stl", b"\x1f\x8b\x08\x00" + bytes(96), "convert {file} {out}.vdb", ["gzip-compressed data", "decompress it"])
    case("sniff_vdb.stl", b" BDV" + bytes(200), "mass {file}", ["an OpenVDB file", ".vdb"])
    case("sniff_json.off", '{"format": "ffd-implicit"}\n', "mass {file}", ["JSON", ".json"])
    b = off()
    b[2 + 8 + 4] = "3 2 9 6"
    case("sniff_off_named_stl.stl", text(b), "mass {file}", [":15: ", "face 4: vertex index 9 is out of range"])
    # Text in place of the 3MF zip container.
    case("sniff_not_a_3mf.3mf", "solid not really a 3mf\n", "mass {file}",
         ["no mesh format read here", "begins with text 'solid not really a 3mf'"])


def vdb_cases():
    case("vdb_not_a_vdb.vdb", "this is a text file, not OpenVDB\n", "mass {file}", ["not a readable VDB file"])
    # 3MF is a zip container read by lib3mf; a damaged one must be refused in one line.
    case("mesh_damaged_3mf.3mf", b"PK\x03\x04" + bytes(26) + b"x" * 40, "mass {file}", ["not a readable 3MF file"],
         category="3mf")
    case("vdb_fog_volume.vdb", None, "mass {file}", ["no float level-set grid", "fog volume"], generated="fog_volume")
    case("vdb_vec3_grid.vdb", None, "mass {file}", ["no float level-set grid", "vec3s"], generated="vec3_grid")
    case("vdb_fog_named.vdb", None, "convert {file} {out}.stl --grid density", ["grid 'density' is a fog volume, not a level set"],
         generated="fog_volume")
    # The structural check (io/levelset/src/header.cpp) sees that the grid's stream positions pass the end.
    case("vdb_truncated.vdb", None, "mass {file}", ["corrupt VDB file: grid 0", "past the end", "truncated or damaged"],
         generated="truncated_level_set")


def guard_cases():
    # Not a malformed file: a valid mesh with a voxel so small the level set would exceed the voxel budget.
    CASES.append({"file": "good/cube.off", "command": "convert {file} {out}.vdb --voxel 1e-5", "exit": 1,
                  "expect": ["narrow-band voxels", "limit 2e+08", "raise --max-voxels (now 200000000)"], "category": "voxelguard"})
    CASES.append({"file": "good/cube.off", "command": "convert {file} {out}.vdb --voxel 0.01 --max-voxels 1000", "exit": 1,
                  "expect": ["limit 1e+03", "raise --max-voxels (now 1000)"], "category": "voxelguard"})
    case("vdb_level_set_sphere.vdb", None, "warp {file} {out}.vdb --stack {good_stack} --max-voxels 10",
         ["level-set warp would evaluate", "raise --max-voxels (now 10)"], category="voxelguard", generated="level_set")


def command_cases():
    """The same refusals through the other commands that read a solid, a stack or points."""
    extra = [
        ("obj_missing_vertex.obj", "classify {file} {good_points}", [":15: ", "face 5 refers to vertex 9"], "obj"),
        ("off_nan.off", "lattice fit {file} --degree 2 2 2 -o {out}.json", [":8: ", "non-finite coordinate 'nan' (vertex 5)"], "off"),
        ("stl_bin_truncated_mid.stl", "check {good_stack} --solid {file}", ["triangle 5 is incomplete"], "stl"),
        ("stack_degree_13.json", "inverse {file} {good_points}", ["stages[0].degree[0] is 13"], "stack"),
        ("stack_unknown_type.json", "mass {good_mesh} --stack {file}", ["stages[0].type \"wibble\""], "stack"),
        ("stack_twist_parallel_toward.json", "map {file} {good_points}", ["stages[0].toward", "parallel"], "stack"),
        ("stack_taper_scale_zero.json", "warp {good_mesh} {out}.stl --stack {file}", ["stages[0].scale is 0.0"], "stack"),
        ("stack_wrong_count.json", "classify {good_mesh} {good_points} --stack {file}", ["has 7 entries, expected 8"], "stack"),
        ("implicit_negative_radius.json", "lattice fit {file} --degree 1 1 1", ["solid (sphere)", "radius"], "implicit"),
        ("ply_nan.ply", "warp {file} {out}.ply --stack {good_stack}", [":16: ", "vertex 6", "non-finite value 'nan'"], "ply"),
        ("amf_index_out_of_range.amf", "convert {file} {out}.vdb", [":21: ", "triangle 5: <v3> 8 is out of range"], "amf"),
        ("amf_missing_x.amf", "check {good_stack} --solid {file}", [":8: ", "vertex 2 has no <x> coordinate"], "amf"),
        ("sniff_text.stl", "warp {file} {out}.stl --stack {good_stack}", ["no mesh format read here"], "sniff"),
    ]
    for name, command, expect, category in extra:
        assert any(c["file"] == name for c in CASES), name
        CASES.append({"file": name, "command": command, "exit": 1, "expect": expect, "category": category})


def main():
    for name in os.listdir(HERE):
        if name not in ("make_bad.py", "good", "README.md"):
            os.remove(os.path.join(HERE, name))
    mesh_cases()
    amf_cases()
    sniff_cases()
    stack_cases()
    procedural_cases()
    blend_cases()
    sbe_cases()
    skin_cases()
    points_cases()
    implicit_cases()
    vdb_cases()
    guard_cases()
    command_cases()
    files = {c["file"] for c in CASES}
    with open(os.path.join(HERE, "manifest.json"), "w") as f:
        json.dump({"cases": CASES}, f, indent=1)
        f.write("\n")
    by = {}
    for c in CASES:
        by[c["category"]] = by.get(c["category"], 0) + 1
    print(len(CASES), "cases,", len(files), "files:", ", ".join("%s %d" % kv for kv in sorted(by.items())))


if __name__ == "__main__":
    main()
