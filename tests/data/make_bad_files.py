#!/usr/bin/env python3
"""Writes tests/data/bad-scenes/ and bad-models/: one broken file per rule of
hv-scene/1 and hv-model/1, and cases.tsv with the message each must produce
after "FILE: " (a trailing * means the message starts with that text).

Run it again after changing a rule; the files are committed so a reviewer can
read each case."""
import copy, json, os

HERE = os.path.dirname(os.path.abspath(__file__))

BASE_SCENE = {
    "format": "hv-scene/1",
    "name": "broken",
    "floor": {"size": [0.6, 0.6], "friction": 0.5},
    "objects": [
        {"id": "saucer", "shape": {"type": "cylinder", "radius": 0.07, "height": 0.015},
         "on": "floor", "pose": {"x": 0.0, "y": 0.0, "yaw": 0.0}, "mass": 0.2,
         "friction": 0.4, "constraint": {"type": "free"}, "markers": "auto"},
        {"id": "cup", "shape": {"type": "cylinder", "radius": 0.04, "height": 0.08},
         "on": "saucer", "pose": {"x": 0.0, "y": 0.0, "yaw": 0.0}, "mass": 0.3,
         "friction": 0.3, "constraint": {"type": "axis"}, "markers": "auto"},
        {"id": "block", "shape": {"type": "box", "size": [0.05, 0.05, 0.05]},
         "on": "floor", "pose": {"x": 0.2, "y": 0.2, "yaw": 0.0}, "mass": 0.2,
         "constraint": {"type": "free"}},
    ],
    "devices": {"range_sensor": {"width": 512, "height": 242, "noise_m": 0.0003, "dropout": 0.0}},
    "seed": 1,
}

def scene(mutate):
    s = copy.deepcopy(BASE_SCENE)
    mutate(s)
    return json.dumps(s, indent=2) + "\n"

def setp(path, value):
    def f(doc):
        cur = doc
        for k in path[:-1]:
            cur = cur[k]
        cur[path[-1]] = value
    return f

def delp(path):
    def f(doc):
        cur = doc
        for k in path[:-1]:
            cur = cur[k]
        del cur[path[-1]]
    return f

def seq(*fs):
    def f(doc):
        for g in fs:
            g(doc)
    return f

def rail(doc, **extra):
    doc["objects"][2]["constraint"] = dict({"type": "rail", "direction": [1.0, 0.0]}, **extra)

def many_objects(doc):
    doc["objects"] = [
        {"id": "b%d" % i, "shape": {"type": "box", "size": [0.01, 0.01, 0.01]}, "on": "floor",
         "pose": {"x": -0.28 + 0.02 * (i % 25), "y": -0.28 + 0.02 * (i // 25)}, "mass": 0.01}
        for i in range(65)]

SCENE_CASES = [
    ("not-json", '{"format": "hv-scene/1",\n  "name": }\n', '(document): not valid JSON (line 2, column 11):*'),
    ("root-not-object", "[]\n", "(document): must be an object, got an array"),
    ("duplicate-key", '{"format": "hv-scene/1", "format": "hv-scene/1"}\n', '/format: duplicate key "format"'),
    ("wrong-format", scene(setp(["format"], "hv-scene/2")), '/format: must be "hv-scene/1", got "hv-scene/2"'),
    ("missing-format", scene(delp(["format"])), "/format: is required"),
    ("bad-name", scene(setp(["name"], "Desk Scene")), '/name: "Desk Scene" must match [a-z0-9-]{1,64}'),
    ("floor-size-negative", scene(setp(["floor", "size"], [-0.6, 0.6])), "/floor/size/0: must be > 0, got -0.6"),
    ("floor-size-short", scene(setp(["floor", "size"], [0.6])), "/floor/size: must have exactly 2 elements, got 1"),
    ("floor-friction-missing", scene(delp(["floor", "friction"])), "/floor/friction: is required"),
    ("no-objects", scene(setp(["objects"], [])), "/objects: must have 1 to 64 elements, got 0"),
    ("too-many-objects", scene(many_objects), "/objects: must have 1 to 64 elements, got 65"),
    ("objects-not-array", scene(setp(["objects"], {})), "/objects: must be an array, got an object"),
    ("bad-id", scene(setp(["objects", 0, "id"], "Saucer!")), '/objects/0/id: "Saucer!" must match [a-z0-9_-]{1,32}'),
    ("reserved-id", scene(setp(["objects", 2, "id"], "floor")), '/objects/2/id: "floor" is reserved for the table'),
    ("duplicate-id", scene(setp(["objects", 2, "id"], "cup")), '/objects/2/id: "cup" is already the id of /objects/1'),
    ("unknown-shape", scene(setp(["objects", 2, "shape"], {"type": "sphere", "radius": 0.02})),
     '/objects/2/shape/type: must be "box" or "cylinder", got "sphere"'),
    ("box-size-zero", scene(setp(["objects", 2, "shape", "size"], [0.05, 0.05, 0])), "/objects/2/shape/size/2: must be > 0, got 0"),
    ("cylinder-no-radius", scene(delp(["objects", 0, "shape", "radius"])), "/objects/0/shape/radius: is required"),
    ("on-unknown", scene(setp(["objects", 1, "on"], "shelf")), '/objects/1/on: "shelf" names no object'),
    ("on-missing", scene(delp(["objects", 1, "on"])), "/objects/1/on: is required"),
    ("on-cycle", scene(seq(setp(["objects", 0, "on"], "cup"))), "/objects/0/on: support cycle: saucer -> cup -> saucer"),
    ("on-self", scene(setp(["objects", 2, "on"], "block")), "/objects/2/on: support cycle: block -> block"),
    ("centre-off-parent", scene(setp(["objects", 1, "pose", "x"], 0.1)),
     '/objects/1/pose: centre (0.1, 0) lies off the top face of "saucer"'),
    ("centre-off-floor", scene(setp(["objects", 2, "pose", "x"], 0.35)),
     '/objects/2/pose: centre (0.35, 0.2) lies off the top face of "floor"'),
    ("overlap", scene(setp(["objects", 2, "pose"], {"x": 0.09, "y": 0.0, "yaw": 0.0})),
     '/objects/2/pose: "block" overlaps "saucer" (/objects/0) by 5.00 mm'),
    ("overlap-turned", scene(seq(setp(["objects", 2, "shape", "size"], [0.2, 0.02, 0.05]),
                                 setp(["objects", 2, "pose"], {"x": 0.0, "y": 0.14, "yaw": 1.5707963267948966}))),
     '/objects/2/pose: "block" overlaps "saucer" (/objects/0) by 30.00 mm'),
    ("pose-missing-x", scene(delp(["objects", 2, "pose", "x"])), "/objects/2/pose/x: is required"),
    ("yaw-string", scene(setp(["objects", 2, "pose", "yaw"], "0.3")), "/objects/2/pose/yaw: must be a number, got a string"),
    ("non-finite", '{"format": "hv-scene/1", "name": "x", "floor": {"size": [0.6, 1e999]}}\n',
     "/floor/size/1: must be a finite number, got 1e999"),
    ("mass-zero", scene(setp(["objects", 2, "mass"], 0)), "/objects/2/mass: must be > 0, got 0"),
    ("mass-missing", scene(delp(["objects", 2, "mass"])), "/objects/2/mass: is required"),
    ("friction-negative", scene(setp(["objects", 0, "friction"], -0.1)), "/objects/0/friction: must be >= 0, got -0.1"),
    ("constraint-unknown-type", scene(setp(["objects", 1, "constraint"], {"type": "hinge"})),
     '/objects/1/constraint/type: must be one of "free", "bounded", "rail", "axis", "fixed", got "hinge"'),
    ("rail-no-direction", scene(setp(["objects", 2, "constraint"], {"type": "rail"})), "/objects/2/constraint/direction: is required"),
    ("rail-zero-direction", scene(lambda d: rail(d, direction=[0.0, 0.0])), "/objects/2/constraint/direction: must not be the zero vector"),
    ("rail-limits-reversed", scene(lambda d: rail(d, limits=[0.08, -0.05])),
     "/objects/2/constraint/limits: lower limit 0.08 must not exceed upper limit -0.05"),
    ("rail-limits-exclude-start", scene(lambda d: rail(d, limits=[0.01, 0.05])),
     "/objects/2/constraint/limits: limits are offsets from the start position and must contain 0, got [0.01, 0.05]"),
    ("bounded-no-limits", scene(setp(["objects", 2, "constraint"], {"type": "bounded"})), "/objects/2/constraint/limits: is required"),
    ("bounded-no-y", scene(setp(["objects", 2, "constraint"], {"type": "bounded", "limits": {"x": [-0.01, 0.01]}})),
     "/objects/2/constraint/limits/y: is required"),
    ("axis-center-short", scene(setp(["objects", 1, "constraint"], {"type": "axis", "center": [0.0]})),
     "/objects/1/constraint/center: must have exactly 2 elements, got 1"),
    ("markers-bad-word", scene(setp(["objects", 2, "markers"], "none")),
     '/objects/2/markers: must be "auto" or a list of [x, y], got "none"'),
    ("marker-off-top", scene(setp(["objects", 2, "markers"], [[0.0, 0.0], [0.04, 0.0]])),
     "/objects/2/markers/1: mark (0.04, 0) lies off the object's top face"),
    ("dropout-above-one", scene(setp(["devices", "range_sensor", "dropout"], 1.5)),
     "/devices/range_sensor/dropout: must be in [0, 1], got 1.5"),
    ("width-fraction", scene(setp(["devices", "range_sensor", "width"], 512.5)),
     "/devices/range_sensor/width: must be an integer, got a number 512.5"),
    ("camera-noise-negative", scene(setp(["devices", "camera"], {"noise_dn": -1})),
     "/devices/camera/noise_dn: must be >= 0, got -1"),
    ("force-zero", scene(setp(["devices", "manipulator"], {"max_force_n": 0})),
     "/devices/manipulator/max_force_n: must be > 0, got 0"),
    ("fault-unknown-device", scene(setp(["devices", "faults"], {"timeout": ["gripper"]})),
     '/devices/faults/timeout/0: must be "range_sensor", "camera" or "manipulator", got "gripper"'),
    ("fault-occlusion-above-one", scene(setp(["devices", "faults"], {"occluded_marks": 1.2})),
     "/devices/faults/occluded_marks: must be in [0, 1], got 1.2"),
    ("seed-fraction", scene(setp(["seed"], 1.5)), "/seed: must be an integer, got a number 1.5"),
]

BASE_MODEL = {
    "format": "hv-model/1", "scene": "cup-and-saucer", "version": 3, "complete": True,
    "nodes": [
        {"id": "FL", "kind": "floor"},
        {"id": "FREE", "kind": "free_space"},
        {"id": "o1", "kind": "object", "centroid": [0.0, 0.0, 0.0075], "bbox_min": [-0.07, -0.07, 0.0],
         "bbox_max": [0.07, 0.07, 0.015], "top_height": 0.015, "volume": 0.000231,
         "footprint": [[0.07, 0.0], [0.0, 0.07], [-0.07, 0.0], [0.0, -0.07]], "mass": None, "friction": None,
         "markers": [[0.05, 0.0, 0.015]]},
        {"id": "o2", "kind": "object", "centroid": [0.0, 0.0, 0.055], "bbox_min": [-0.04, -0.04, 0.015],
         "bbox_max": [0.04, 0.04, 0.095], "top_height": 0.095, "volume": 0.0004,
         "footprint": [[0.04, 0.0], [0.0, 0.04], [-0.04, 0.0], [0.0, -0.04]], "mass": None, "friction": None,
         "markers": [[0.02, 0.0, 0.095]]},
    ],
    "arcs": [
        {"kind": "support", "parent": "FL", "child": "o1",
         "constraint": {"type": "free", "dof_translation": 2, "dof_rotation": 1, "confidence": 0.98},
         "contact": {"height": 0.0, "polygon": [[0.07, 0.0], [0.0, 0.07], [-0.07, 0.0]]},
         "free_space": {"polygon": [[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]]},
         "evidence": {"pushes": [{"point": [0.07, 0.0, 0.008], "direction": [0.0, 1.0], "distance": 0.02,
                                  "peak_force_n": 0.9,
                                  "motion": {"theta": 0.12, "t": [0.001, 0.011], "rms_residual_m": 0.0002},
                                  "relative_motion": {"theta": 0.12, "t": [0.001, 0.011]}}]}},
        {"kind": "support", "parent": "o1", "child": "o2",
         "constraint": {"type": "axis", "dof_translation": 0, "dof_rotation": 1, "center": [0.0, 0.0],
                        "confidence": 0.95}},
        {"kind": "free", "child": "o2"},
    ],
}

def model(mutate):
    m = copy.deepcopy(BASE_MODEL)
    mutate(m)
    return json.dumps(m, indent=2) + "\n"

def add_third(m, parent="FL"):
    o3 = copy.deepcopy(BASE_MODEL["nodes"][2])
    o3["id"] = "o3"
    m["nodes"].append(o3)
    m["arcs"].append({"kind": "support", "parent": parent, "child": "o3",
                      "constraint": {"type": "free", "dof_translation": 2, "dof_rotation": 1, "confidence": 0.9}})
    m["arcs"].append({"kind": "free", "child": "o3"})

MODEL_CASES = [
    ("not-json", "{\n", "(document): not valid JSON (line 2, column 1):*"),
    ("wrong-format", model(setp(["format"], "hv-model/0")), '/format: must be "hv-model/1", got "hv-model/0"'),
    ("no-floor", model(lambda m: m["nodes"].pop(0)), '/nodes: must have exactly one node of kind "floor", got 0'),
    ("floor-wrong-id", model(setp(["nodes", 0, "id"], "F")), '/nodes/0/id: the floor node must have id "FL", got "F"'),
    ("two-free-spaces", model(lambda m: m["nodes"].append({"id": "FREE", "kind": "free_space"})),
     '/nodes/4/id: "FREE" is already the id of /nodes/1'),
    ("bad-node-kind", model(setp(["nodes", 3, "kind"], "thing")), '/nodes/3/kind: must be "floor", "free_space" or "object", got "thing"'),
    ("bbox-inverted", model(setp(["nodes", 2, "bbox_min"], [0.08, -0.07, 0.0])), "/nodes/2/bbox_min/0: must not exceed bbox_max/0"),
    ("volume-negative", model(setp(["nodes", 2, "volume"], -1.0)), "/nodes/2/volume: must be >= 0, got -1"),
    ("mass-zero", model(setp(["nodes", 2, "mass"], 0.0)), "/nodes/2/mass: must be > 0, got 0"),
    ("no-support-arc", model(lambda m: m["arcs"].pop(1)), '/nodes/3: object "o2" has no support arc'),
    ("two-support-arcs", model(lambda m: m["arcs"].append(copy.deepcopy(m["arcs"][1]))),
     '/arcs/3/child: "o2" already has a support arc: /arcs/1'),
    ("parent-unknown", model(setp(["arcs", 1, "parent"], "o9")), '/arcs/1/parent: "o9" must be "FL" or an object node'),
    ("support-cycle", model(setp(["arcs", 0, "parent"], "o2")),
     '/arcs/0/parent: support arcs must form a tree rooted at "FL": cycle o1 -> o2 -> o1'),
    ("constraint-bad-type", model(setp(["arcs", 1, "constraint", "type"], "hinge")),
     '/arcs/1/constraint/type: must be one of "free", "bounded", "rail", "axis", "fixed", "unknown", got "hinge"'),
    ("dof-mismatch", model(setp(["arcs", 1, "constraint", "dof_translation"], 1)),
     '/arcs/1/constraint/dof_translation: must be 0 for type "axis", got 1'),
    ("axis-no-center", model(delp(["arcs", 1, "constraint", "center"])), "/arcs/1/constraint/center: is required"),
    ("rail-not-unit", model(setp(["arcs", 1, "constraint"], {"type": "rail", "dof_translation": 1, "dof_rotation": 0,
                                                            "direction": [2.0, 0.0], "confidence": 0.9})),
     "/arcs/1/constraint/direction: must have unit length, got length 2.000000"),
    ("confidence-above-one", model(setp(["arcs", 0, "constraint", "confidence"], 1.5)),
     "/arcs/0/constraint/confidence: must be in [0, 1], got 1.5"),
    ("unknown-but-complete", model(setp(["arcs", 1, "constraint"], {"type": "unknown", "dof_translation": None,
                                                                   "dof_rotation": None, "confidence": 0.0})),
     '/arcs/1/constraint/type: "unknown" is not allowed in a model with "complete": true'),
    ("leaf-without-free-arc", model(lambda m: m["arcs"].pop(2)), '/nodes/3: leaf object "o2" needs a free arc to "FREE"'),
    ("free-arc-on-support", model(lambda m: m["arcs"].append({"kind": "free", "child": "o1"})),
     '/arcs/3/child: "o1" supports another object, so it cannot be picked up (no free arc)'),
    ("adjacent-different-parents", model(lambda m: (add_third(m), m["arcs"].append({"kind": "adjacent", "a": "o2", "b": "o3"}))),
     '/arcs/5: adjacent objects must stand on the same parent: "o2" is on "o1", "o3" on "FL"'),
    ("adjacent-self", model(lambda m: m["arcs"].append({"kind": "adjacent", "a": "o1", "b": "o1"})),
     "/arcs/3/b: an object cannot be adjacent to itself"),
    ("push-direction-not-unit", model(setp(["arcs", 0, "evidence", "pushes", 0, "direction"], [0.0, 0.5])),
     "/arcs/0/evidence/pushes/0/direction: must have unit length, got length 0.500000"),
    ("version-zero", model(setp(["version"], 0)), "/version: must be >= 1, got 0"),
    ("complete-not-bool", model(setp(["complete"], "yes")), "/complete: must be true or false, got a string"),
    ("non-finite", model(setp(["nodes", 2, "volume"], "__INF__")), "/nodes/2/volume: must be a finite number, got -1e999"),
]

def write(folder, cases):
    os.makedirs(folder, exist_ok=True)
    for f in os.listdir(folder):
        os.remove(os.path.join(folder, f))
    with open(os.path.join(folder, "cases.tsv"), "w") as tsv:
        tsv.write("# file\texpected message after 'FILE: ' (trailing * = prefix)\n")
        for name, text, expected in cases:
            text = text.replace('"__INF__"', "-1e999")
            with open(os.path.join(folder, name + ".json"), "w") as f:
                f.write(text)
            tsv.write("%s.json\t%s\n" % (name, expected))

write(os.path.join(HERE, "bad-scenes"), SCENE_CASES)
write(os.path.join(HERE, "bad-models"), MODEL_CASES)
print("wrote %d scene and %d model cases" % (len(SCENE_CASES), len(MODEL_CASES)))
