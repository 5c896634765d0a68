"""Writes the 20 object URDFs of the paper's library and library.json.

Run from this folder: `python3 make_objects.py`. The URDFs are committed; this script documents
how they were made (shapes, sizes, centres of mass, frictions) and regenerates them.

Conventions (see README.md): one rigid body per file (several links joined by fixed joints are
merged), primitive collisions, the total mass and the centre of mass in <inertial>, inertia about
the centre of mass (here: a solid box of the object's bounding size, a plausible approximation).
Friction is not part of standard URDF: library.json carries it per object (for the user's URDFs a
<contact><lateral_friction value=".."/></contact> tag in the link is read, else 0.5).
"""

import json
import math

# Lateral noise scale per object (library.json "noise_scale", 1 when absent): the paper tailors
# the noise magnitude to each object. The amplitude is noise_scale x the cell's fraction (1.5 since
# 2026-12-17; 1.0 when these values were chosen) x the object's half length along y_hand. Light, short objects (brush 58 g, soap bottle 113 g,
# staples box 158 g) hold even with the fingers at their ends, so their noise reaches past the
# ends (partial and empty grasps at the borders); the heavy, long tennis container fails at
# most offsets, so its noise stays nearer the middle. Chosen on 60-grasp samples so that each
# object has at least 15 % of each outcome (docs/notebook/2026-12-13-to-15-simulated-cell.md).
NOISE_SCALE = {"conair_brush": 1.4, "dawn_soap": 1.3, "staples_box": 1.15, "tennis_container": 0.8}

# name -> (set, mass_kg, friction, com_xyz, parts). Parts: (kind, dims, xyz, rpy).
#   box: (sx, sy, sz); cylinder: (radius, length) along z of the part; sphere: (radius,);
#   capsule: (radius, length) along z.
# Elongated objects have their long axis along x of the object frame.
Y90 = (0.0, math.pi / 2, 0.0)  # part z -> object x
X90 = (math.pi / 2, 0.0, 0.0)  # part z -> object -y

OBJECTS = {
    # ---- train ----
    "air_freshener": ("train", 0.215, 0.45, (0.01, 0, 0), [
        ("cylinder", (0.032, 0.19), (0, 0, 0), Y90),
        ("cylinder", (0.026, 0.035), (0.1125, 0, 0), Y90),  # spray cap
    ]),
    "blue_tube": ("train", 0.056, 0.6, (-0.02, 0, 0), [
        ("cylinder", (0.018, 0.12), (-0.02, 0, 0), Y90),
        ("box", (0.04, 0.05, 0.006), (0.06, 0, 0), (0, 0, 0)),  # crimped end
        ("cylinder", (0.011, 0.02), (-0.09, 0, 0), Y90),  # cap
    ]),
    "conair_brush": ("train", 0.058, 0.4, (0.045, 0, 0.002), [
        ("box", (0.12, 0.026, 0.02), (-0.055, 0, 0), (0, 0, 0)),  # handle
        ("box", (0.09, 0.06, 0.03), (0.05, 0, 0.004), (0, 0, 0)),  # head
        ("box", (0.08, 0.05, 0.012), (0.05, 0, 0.025), (0, 0, 0)),  # bristles
    ]),
    "dawn_soap": ("train", 0.113, 0.3, (-0.01, 0, 0), [
        ("box", (0.15, 0.07, 0.042), (-0.01, 0, 0), (0, 0, 0)),
        ("cylinder", (0.014, 0.03), (0.08, 0, 0), Y90),
    ]),
    "dog_bone": ("train", 0.172, 0.65, (0, 0, 0), [
        ("cylinder", (0.013, 0.12), (0, 0, 0), Y90),
        ("sphere", (0.022,), (0.07, 0.016, 0), (0, 0, 0)),
        ("sphere", (0.022,), (0.07, -0.016, 0), (0, 0, 0)),
        ("sphere", (0.022,), (-0.07, 0.016, 0), (0, 0, 0)),
        ("sphere", (0.022,), (-0.07, -0.016, 0), (0, 0, 0)),
    ]),
    "elmers_glue": ("train", 0.146, 0.5, (-0.015, 0, 0), [
        ("cylinder", (0.027, 0.13), (-0.015, 0, 0), Y90),
        ("cylinder", (0.017, 0.02), (0.06, 0, 0), Y90),
        ("cylinder", (0.008, 0.025), (0.0825, 0, 0), Y90),  # nozzle
    ]),
    "glucose_bottle": ("train", 0.274, 0.5, (-0.01, 0, 0), [
        ("cylinder", (0.034, 0.14), (-0.01, 0, 0), Y90),
        ("cylinder", (0.02, 0.03), (0.075, 0, 0), Y90),
    ]),
    "dorcy_flashlight": ("train", 0.293, 0.55, (-0.02, 0, 0), [
        ("cylinder", (0.019, 0.15), (-0.02, 0, 0), Y90),  # body (batteries)
        ("cylinder", (0.027, 0.05), (0.08, 0, 0), Y90),  # head
    ] + [("cylinder", (0.0225, 0.005), (-0.085 + 0.016 * i, 0, 0), Y90) for i in range(8)]),  # ridges
    "extension_cord": ("train", 0.137, 0.7, (0, 0, 0), [
        ("capsule", (0.01, 0.021), (0.03 * math.cos(a), 0.03 * math.sin(a), 0.0),
         (0.0, math.pi / 2, a + math.pi / 2))
        for a in [i * math.pi / 4 for i in range(8)]
    ] + [("box", (0.04, 0.03, 0.02), (0.06, 0, 0), (0, 0, 0))]),  # plug
    "staples_box": ("train", 0.158, 0.3, (0, 0, 0), [
        ("box", (0.15, 0.066, 0.042), (0, 0, 0), (0, 0, 0)),
    ]),
    "speed_stick": ("train", 0.273, 0.5, (-0.01, 0, 0), [
        ("box", (0.13, 0.056, 0.032), (-0.01, 0, 0), (0, 0, 0)),
        ("capsule", (0.016, 0.024), (-0.01, 0, 0), X90),  # rounded flanks
        ("box", (0.02, 0.05, 0.03), (0.065, 0, 0), (0, 0, 0)),  # cap rim
    ]),
    "tennis_container": ("train", 0.223, 0.45, (0, 0, 0), [
        ("cylinder", (0.038, 0.24), (0, 0, 0), Y90),
        ("cylinder", (0.04, 0.012), (0.122, 0, 0), Y90),  # lid rim
    ]),
    # ---- test ----
    "black_pepper": ("test", 0.233, 0.5, (-0.01, 0, 0), [
        ("cylinder", (0.033, 0.11), (-0.01, 0, 0), Y90),
        ("cylinder", (0.035, 0.02), (0.055, 0, 0), Y90),
    ]),
    "heavy_playdoh": ("test", 0.332, 0.55, (0, 0, 0), [
        ("cylinder", (0.042, 0.095), (0, 0, 0), (0, 0, 0)),
        ("cylinder", (0.044, 0.012), (0, 0, 0.0535), (0, 0, 0)),  # lid
    ]),
    "logitech_mouse": ("test", 0.123, 0.55, (0.01, 0, -0.006), [
        ("box", (0.105, 0.06, 0.012), (0, 0, -0.012), (0, 0, 0)),
        ("capsule", (0.022, 0.05), (0.005, 0, 0.0), Y90),
    ]),
    "metal_bar": ("test", 0.255, 0.35, (0, 0, 0), [
        ("box", (0.2, 0.026, 0.02), (0, 0, 0), (0, 0, 0)),
    ]),
    "satin_care": ("test", 0.276, 0.45, (0.015, 0, 0), [
        ("cylinder", (0.03, 0.16), (0, 0, 0), Y90),
        ("cylinder", (0.027, 0.03), (0.095, 0, 0), Y90),
    ]),
    "soy_milk": ("test", 0.261, 0.5, (0, 0, -0.01), [
        ("box", (0.11, 0.065, 0.04), (0, 0, 0), (0, 0, 0)),
        ("box", (0.02, 0.05, 0.03), (0.065, 0, 0), (0, 0, 0)),  # folded top
    ]),
    "tomato_can": ("test", 0.367, 0.45, (0, 0, 0), [
        ("cylinder", (0.037, 0.105), (0, 0, 0), (0, 0, 0)),
    ]),
    "zzzquil_bottle": ("test", 0.237, 0.5, (-0.015, 0, 0), [
        ("box", (0.14, 0.075, 0.045), (-0.015, 0, 0), (0, 0, 0)),
        ("cylinder", (0.016, 0.03), (0.07, 0, 0), Y90),
    ]),
}


def part_extent(kind, dims, xyz, rpy):
    """Axis-aligned bounds (lo, hi) of a part in the object frame (conservative)."""
    if kind == "box":
        half = [d / 2 for d in dims]
    elif kind == "sphere":
        half = [dims[0]] * 3
    else:
        r, length = dims
        h = length / 2 + (r if kind == "capsule" else 0.0)
        # part z axis in object frame
        ro, pi, ya = rpy
        zx = math.cos(ya) * math.sin(pi) * math.cos(ro) + math.sin(ya) * math.sin(ro)
        zy = math.sin(ya) * math.sin(pi) * math.cos(ro) - math.cos(ya) * math.sin(ro)
        zz = math.cos(pi) * math.cos(ro)
        half = [abs(c) * h + r * math.sqrt(max(0.0, 1 - c * c)) for c in (zx, zy, zz)]
        return [xyz[i] - half[i] for i in range(3)], [xyz[i] + half[i] for i in range(3)]
    return [xyz[i] - half[i] for i in range(3)], [xyz[i] + half[i] for i in range(3)]


def geometry(kind, dims):
    if kind == "box":
        return f'<box size="{dims[0]:.4f} {dims[1]:.4f} {dims[2]:.4f}"/>'
    if kind == "sphere":
        return f'<sphere radius="{dims[0]:.4f}"/>'
    return f'<{kind} radius="{dims[0]:.4f}" length="{dims[1]:.4f}"/>'


def main():
    library = []
    for name, (oset, mass, mu, com, parts) in OBJECTS.items():
        lo = [1e9] * 3
        hi = [-1e9] * 3
        for kind, dims, xyz, rpy in parts:
            plo, phi = part_extent(kind, dims, xyz, rpy)
            lo = [min(a, b) for a, b in zip(lo, plo)]
            hi = [max(a, b) for a, b in zip(hi, phi)]
        s = [hi[i] - lo[i] for i in range(3)]
        ixx = mass * (s[1] ** 2 + s[2] ** 2) / 12
        iyy = mass * (s[0] ** 2 + s[2] ** 2) / 12
        izz = mass * (s[0] ** 2 + s[1] ** 2) / 12
        lines = [
            '<?xml version="1.0"?>',
            f"<!-- {name}: {mass * 1000:.0f} g ({oset} set of the paper). Generated by make_objects.py. -->",
            f'<robot name="{name}">',
            f'  <link name="{name}">',
            "    <inertial>",
            f'      <origin xyz="{com[0]:.4f} {com[1]:.4f} {com[2]:.4f}"/>',
            f'      <mass value="{mass:.3f}"/>',
            f'      <inertia ixx="{ixx:.3e}" ixy="0" ixz="0" iyy="{iyy:.3e}" iyz="0" izz="{izz:.3e}"/>',
            "    </inertial>",
        ]
        for i, (kind, dims, xyz, rpy) in enumerate(parts):
            for tag in ("visual", "collision"):
                lines += [
                    f'    <{tag} name="{name}_{i}">',
                    f'      <origin xyz="{xyz[0]:.4f} {xyz[1]:.4f} {xyz[2]:.4f}" '
                    f'rpy="{rpy[0]:.6f} {rpy[1]:.6f} {rpy[2]:.6f}"/>',
                    f"      <geometry>{geometry(kind, dims)}</geometry>",
                    f"    </{tag}>",
                ]
        lines += ["  </link>", "</robot>", ""]
        with open(f"{name}.urdf", "w") as f:
            f.write("\n".join(lines))
        entry = {"name": name, "set": oset, "urdf": f"{name}.urdf", "friction": mu}
        if name in NOISE_SCALE:
            entry["noise_scale"] = NOISE_SCALE[name]
        library.append(entry)
    with open("library.json", "w") as f:
        json.dump({"objects": library}, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
