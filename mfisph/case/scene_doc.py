"""The scene file format as Markdown, generated from the schema and the ``Numerics`` docstring.

``mfisph scene-doc > docs/scene-format.md``; a test keeps the committed page equal to this
output, so the page cannot drift from the code that validates scenes.
"""

from __future__ import annotations

import re
from dataclasses import fields

from mfisph.case.scene import SCENE_SCHEMA
from mfisph.defaults import SMAGORINSKY_CS, Numerics

KEYS = [
    # (key, type, unit, default, meaning)
    ("name", "string", "", "required", "scene name: letters, digits, `_ . -`"),
    ("description", "string", "", '""', "one line, written into every output file"),
    ("dx", "number", "m", "0.01", "particle spacing (overridden by `mfisph run --dx`)"),
    ("gravity", "[gx, gy]", "m/s2", "[0, -9.81]", "gravitational acceleration"),
    ("free_surface", "boolean", "", "true",
     "false for a closed box: the pressure level is then pinned at one particle"),
    ("fluids", "mapping name -> {density, viscosity}", "kg/m3, m2/s", "required",
     "every fluid, with its rest density and kinematic viscosity (default 1e-6)"),
    ("walls", "list of {box: [[x0, y0], [x1, y1]]} or {polygon: [[x, y], ...]}", "m",
     "required", "solid walls; a polygon closes (last vertex = first); optional `name`"),
    ("blocks", "list of {fluid, box or polygon}", "m", "required",
     "where each fluid starts; blocks must not overlap each other or a wall"),
    ("turbulence", "{model: sps or none, cs}", "", f"{{model: sps, cs: {SMAGORINSKY_CS}}}",
     "SPS Smagorinsky closure (paper eq 14-15); cs = 0 switches it off"),
    ("time", "{end, output_interval, snapshots}", "s", "end required; interval end/50",
     "end time, frame interval, extra output times (the figures' snapshots)"),
    ("domain", "{top_margin, lost_volume_limit}", "m, fraction",
     "{top_margin: 1.0, lost_volume_limit: 0.001}",
     "a fluid particle may fly top_margin above the highest wall top; one that leaves is "
     "removed and counted, and the run stops once a fluid has lost more than "
     "lost_volume_limit of its volume"),
    ("numerics", "mapping", "", "{}", "any field of the table below"),
]


def _numerics_docs() -> dict:
    doc = Numerics.__doc__ or ""
    out = {}
    for m in re.finditer(r"^    (\w+) : (\w+)\n((?:        .*\n?)+)", doc, re.M):
        text = " ".join(line.strip() for line in m.group(3).splitlines())
        out[m.group(1)] = text
    return out


def markdown() -> str:
    lines = ["# Scene file format", "",
             "A scene is a YAML mapping (see `config/scenes/`); `mfisph run` and `load_scene` "
             "check it against the schema in `mfisph/case/scene.py` and reject it with one line "
             "naming the key. Unknown keys are errors. This page is generated "
             "(`mfisph scene-doc`).", "",
             "| key | type | unit | default | meaning |", "|---|---|---|---|---|"]
    schema_keys = set(SCENE_SCHEMA["properties"])
    for key, typ, unit, default, meaning in KEYS:
        if key not in schema_keys:  # pragma: no cover - guarded by the test
            raise KeyError(key)
        lines.append(f"| `{key}` | {typ} | {unit} | {default} | {meaning} |")
    lines += ["", "## `numerics:`", "",
              "Every numerical choice the paper leaves open (`mfisph/defaults.py`); also "
              "`mfisph run --set KEY=VALUE`. Each run writes the ones that act as "
              "`numerics_*` attributes.", "",
              "| key | type | default | meaning |", "|---|---|---|---|"]
    docs = _numerics_docs()
    defaults = Numerics()
    for f in fields(Numerics):
        text = docs.get(f.name, "").replace("|", "\\|")
        lines.append(f"| `{f.name}` | {f.type} | `{getattr(defaults, f.name)!r}` | {text} |")
    return "\n".join(lines) + "\n"
