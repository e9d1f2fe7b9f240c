#!/usr/bin/env python3
"""Writes the hand-made malformed inputs of fixtures/bad/ that are easier to describe as
code than to type: glTF documents, GLB containers, route files and the BVH files added
for issue #9. Run from the repository root: python3 scripts/make-bad-fixtures.py
Each file is small and refused by `mps` with exit 2 (crates/cli/tests/robust_corpus.rs)."""
import base64, json, os, struct

BAD = "fixtures/bad"
HEAD = """HIERARCHY
ROOT Hips
{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT Leg
\t{
\t\tOFFSET 0 -10 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{
\t\t\tOFFSET 0 -10 0
\t\t}
\t}
}
"""
GOOD = HEAD + "MOTION\nFrames: 2\nFrame Time: 0.033333\n0 90 0 0 0 0 0 0 0\n0 90 1 0 0 0 0 0 0\n"


def put(name, data):
    path = os.path.join(BAD, name)
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(path, mode, **({} if mode == "wb" else {"newline": ""})) as f:
        f.write(data)


def cut(marker, keep_marker=False):
    i = GOOD.index(marker)
    return GOOD[: i + (len(marker) if keep_marker else 0)]


# --- BVH --------------------------------------------------------------------------
put("truncated_in_offset.bvh", cut("-10 0\n\t\tCHANNELS") + "-10")
put("truncated_in_channels.bvh", cut("Xrotation Yrotation\n\t\tEnd"))
put("truncated_in_end_site.bvh", cut("\t\t\tOFFSET 0 -10 0\n\t\t}"))
put("truncated_after_motion.bvh", HEAD + "MOTION\n")
put("truncated_mid_number.bvh", GOOD[: GOOD.rindex("0 0 0 0 0\n")] + "0 0 0 0.")
put("channels_count_seven.bvh", GOOD.replace("CHANNELS 3 Zrotation Xrotation Yrotation",
                                              "CHANNELS 7 Zrotation Xrotation Yrotation"))
put("channels_count_billion.bvh", GOOD.replace("CHANNELS 3 ", "CHANNELS 1000000000 "))
put("channels_count_not_a_number.bvh", GOOD.replace("CHANNELS 3 ", "CHANNELS three "))
put("channels_in_end_site.bvh", GOOD.replace("\t\t\tOFFSET 0 -10 0\n", "\t\t\tOFFSET 0 -10 0\n\t\t\tCHANNELS 1 Xrotation\n"))
put("joint_inside_end_site.bvh", GOOD.replace("\t\t\tOFFSET 0 -10 0\n", "\t\t\tOFFSET 0 -10 0\n\t\t\tJOINT Toe\n\t\t\t{\n\t\t\tOFFSET 0 0 1\n\t\t\t}\n"))
put("two_end_sites.bvh", GOOD.replace("\t}\n}\nMOTION", "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 -1 0\n\t\t}\n\t}\n}\nMOTION"))
put("offset_nan.bvh", GOOD.replace("OFFSET 0 -10 0\n\t\tCHANNELS", "OFFSET 0 NaN 0\n\t\tCHANNELS"))
put("number_overflows_to_inf.bvh", GOOD.replace("0 90 1 0 0", "0 90 1e999 0 0"))
put("frame_time_nan.bvh", GOOD.replace("Frame Time: 0.033333", "Frame Time: nan"))
put("frame_count_negative.bvh", GOOD.replace("Frames: 2", "Frames: -2"))
put("frame_count_overflows_u64.bvh", GOOD.replace("Frames: 2", "Frames: 99999999999999999999999"))
put("frame_count_too_low.bvh", GOOD.replace("Frames: 2", "Frames: 1"))
put("no_channels_but_frames.bvh",
    "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n\n\n")
put("text_after_frame_time.bvh", GOOD.replace("Frame Time: 0.033333", "Frame Time: 0.033333 fps30"))
put("whitespace_only.bvh", " \t\r\n\n   \n")
put("bom_only.bvh", b"\xef\xbb\xbf")
put("utf16_encoded.bvh", GOOD.encode("utf-16"))
put("non_utf8_frame_bytes.bvh", GOOD.replace("0 90 1 0 0", "0 90 1 \xff\xfe 0").encode("latin-1"))
put("nul_bytes.bvh", b"\0" * 64)
put("crlf_truncated_hierarchy.bvh", cut("\tJOINT Leg").replace("\n", "\r\n"))

# --- glTF ---------------------------------------------------------------------------
def f32s(values):
    return struct.pack("<%df" % len(values), *values)


def doc(times=(0.0, 0.5), rots=((0, 0, 0, 1), (0, 0.7071, 0, 0.7071)), edit=None, buffer_uri=True):
    """A two-node skeleton (hips → leg) whose hips rotate over two keys."""
    t = f32s(times)
    r = f32s([c for q in rots for c in q])
    blob = t + r
    d = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "Hips", "translation": [0, 1, 0], "children": [1]},
                  {"name": "Leg", "translation": [0, -0.5, 0]}],
        "buffers": [{"byteLength": len(blob)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(t)},
                        {"buffer": 0, "byteOffset": len(t), "byteLength": len(r)}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(times), "type": "SCALAR",
             "min": [min(times)], "max": [max(times)]},
            {"bufferView": 1, "componentType": 5126, "count": len(rots), "type": "VEC4"},
        ],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}],
                        "samplers": [{"input": 0, "output": 1, "interpolation": "LINEAR"}]}],
    }
    if buffer_uri:
        d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(blob).decode()
    if edit:
        edit(d)
    return d, blob


def gltf(name, **kw):
    d, _ = doc(**kw)
    put(name, json.dumps(d, indent=1))


def glb(d, blob, version=2, length=None):
    js = json.dumps(d).encode()
    js += b" " * (-len(js) % 4)
    blob += b"\0" * (-len(blob) % 4)
    chunks = struct.pack("<I4s", len(js), b"JSON") + js
    if blob:
        chunks += struct.pack("<I4s", len(blob), b"BIN\0") + blob
    total = 12 + len(chunks)
    return struct.pack("<4sII", b"glTF", version, total if length is None else length) + chunks


def setk(path, value):
    def edit(d):
        obj = d
        for k in path[:-1]:
            obj = obj[k]
        obj[path[-1]] = value
    return edit


gltf("no_animation.gltf", edit=lambda d: d.pop("animations"))
gltf("empty_animation.gltf", edit=setk(["animations"], [{"channels": [], "samplers": []}]))
gltf("scale_only_animation.gltf", edit=setk(["animations", 0, "channels", 0, "target", "path"], "scale"))
gltf("accessor_count_beyond_buffer.gltf", edit=setk(["accessors", 1, "count"], 50))
gltf("accessor_missing.gltf", edit=setk(["animations", 0, "samplers", 0, "output"], 9))
gltf("accessor_wrong_type.gltf", edit=setk(["accessors", 1, "type"], "VEC2"))
gltf("accessor_integer_times.gltf", edit=setk(["accessors", 0, "componentType"], 5125))
gltf("accessor_claims_billion_keys.gltf", edit=lambda d: d["accessors"][0].update(count=1000000000) or d["accessors"][0].pop("bufferView"))
gltf("buffer_view_past_buffer.gltf", edit=setk(["bufferViews", 1, "byteOffset"], 4000))
gltf("sparse_accessor.gltf", edit=setk(["accessors", 1, "sparse"],
                                       {"count": 1, "indices": {"bufferView": 0, "componentType": 5125},
                                        "values": {"bufferView": 1}}))
gltf("missing_buffer_file.gltf", edit=setk(["buffers", 0, "uri"], "missing.bin"))
gltf("buffer_absolute_uri.gltf", edit=setk(["buffers", 0, "uri"], "/etc/passwd"))
gltf("buffer_remote_uri.gltf", edit=setk(["buffers", 0, "uri"], "https://example.com/walk.bin"))
gltf("buffer_bad_base64.gltf", edit=setk(["buffers", 0, "uri"], "data:application/octet-stream;base64,@@@@"))
gltf("buffer_shorter_than_claimed.gltf", edit=setk(["buffers", 0, "byteLength"], 4096))
gltf("buffer_without_uri.gltf", buffer_uri=False)
gltf("nan_rotation.gltf", rots=((0, 0, 0, 1), (float("nan"), 0, 0, 1)))
gltf("zero_quaternion.gltf", rots=((0, 0, 0, 1), (0, 0, 0, 0)))
gltf("key_times_decrease.gltf", times=(0.5, 0.0))
gltf("node_cycle.gltf", edit=setk(["nodes", 1, "children"], [0]))
gltf("node_two_parents.gltf", edit=lambda d: d["nodes"].append({"name": "Other", "children": [1]}))
gltf("child_does_not_exist.gltf", edit=setk(["nodes", 1, "children"], [7]))
gltf("channel_targets_missing_node.gltf", edit=setk(["animations", 0, "channels", 0, "target", "node"], 42))
gltf("version_1.gltf", edit=setk(["asset", "version"], "1.0"))
def fine_and_long(d):
    """A rotation keyed every millisecond for 2 ms beside a translation keyed at 0 and
    15,000 s: on the finest grid that is 1.5·10⁷ frames (1.7 GB) from 5 keys."""
    t = f32s([0.0, 15000.0]) + f32s([0, 1, 0, 0, 1, 0])
    d["buffers"].append({"byteLength": len(t), "uri": "data:application/octet-stream;base64,"
                         + base64.b64encode(t).decode()})
    d["bufferViews"] += [{"buffer": 1, "byteOffset": 0, "byteLength": 8},
                         {"buffer": 1, "byteOffset": 8, "byteLength": 24}]
    d["accessors"] += [{"bufferView": 2, "componentType": 5126, "count": 2, "type": "SCALAR",
                        "min": [0.0], "max": [15000.0]},
                       {"bufferView": 3, "componentType": 5126, "count": 2, "type": "VEC3"}]
    d["animations"][0]["samplers"].append({"input": 2, "output": 3})
    d["animations"][0]["channels"].append({"sampler": 1, "target": {"node": 0, "path": "translation"}})


gltf("grid_far_finer_than_keys.gltf", times=(0.0, 0.001, 0.002), rots=((0, 0, 0, 1),) * 3, edit=fine_and_long)
put("not_json.gltf", "{ this is not json")
put("json_array.gltf", "[1, 2, 3]")
put("empty.gltf", "")
put("non_utf8.gltf", b'{"asset": {"version": "2.0\xff\xfe"}}')
d, blob = doc(buffer_uri=False)
good_glb = glb(d, blob)
put("glb_truncated.glb", good_glb[: len(good_glb) // 2])
put("glb_header_only.glb", good_glb[:8])
put("glb_version_1.glb", glb(d, blob, version=1))
put("glb_length_too_small.glb", glb(d, blob, length=8))
put("glb_no_bin_chunk.glb", glb(d, b""))
put("glb_json_chunk_garbage.glb", good_glb[:20] + b"\xff" * (len(good_glb) - 20))
put("empty.glb", b"")

# --- routes (JSON files given to --route) ---------------------------------------------
os.makedirs(os.path.join(BAD, "routes"), exist_ok=True)
for name, text in {
    "empty_points.json": '{"points": [], "closed": false}',
    "one_point.json": '{"points": [[1, 2]], "closed": false}',
    "repeated_point.json": '{"points": [[1, 2], [1, 2], [1, 2]], "closed": false}',
    "closed_one_point.json": '{"points": [[0, 0]], "closed": true}',
    "overflowing_number.json": '{"points": [[0, 0], [1e999, 0]], "closed": false}',
    "nan_literal.json": '{"points": [[0, 0], [NaN, 0]], "closed": false}',
    "point_not_a_pair.json": '{"points": [[0, 0, 0], [1, 0, 2]], "closed": false}',
    "points_missing.json": '{"closed": false}',
    "not_json.json": "points: 0,0 1,1",
    "huge_coordinates.json": '{"points": [[0, 0], [1e300, 0]], "closed": false}',
    "empty.json": "",
}.items():
    put(os.path.join("routes", name), text)
