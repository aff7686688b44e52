"""Scenes as data: the YAML model of a tank, its fluids and its run, validated at the edge.

A scene file names the solid walls (boxes and closed polygons), any number of fluids with
density and kinematic viscosity, the blocks they fill at t = 0, gravity, whether there is a
free surface, the turbulence closure, the end time and the output schedule, and optional
overrides of :class:`mfisph.defaults.Numerics`. :func:`load_scene` checks it against
:data:`SCENE_SCHEMA` and a few geometric rules and raises :class:`SceneError` with one line
naming the problem.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path

import jsonschema
import numpy as np
import yaml

from mfisph.defaults import CHOICES, SMAGORINSKY_CS, Numerics


class SceneError(ValueError):
    """A scene that cannot be run; the message names the key or the problem in one line."""


_point = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
_box = {"type": "array", "items": _point, "minItems": 2, "maxItems": 2}
_polygon = {"type": "array", "items": _point, "minItems": 4}
_shape = {
    "type": "object",
    "properties": {"box": _box, "polygon": _polygon, "name": {"type": "string"}},
    "additionalProperties": False,
    "oneOf": [{"required": ["box"]}, {"required": ["polygon"]}],
}
_numerics_props = {}
for _f in fields(Numerics):
    if _f.name in CHOICES:
        _numerics_props[_f.name] = {"enum": list(CHOICES[_f.name])}
    elif _f.type in ("bool",):
        _numerics_props[_f.name] = {"type": "boolean"}
    elif _f.type in ("int",):
        _numerics_props[_f.name] = {"type": "integer"}
    else:
        _numerics_props[_f.name] = {"type": "number"}

SCENE_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "title": "mfisph scene",
    "type": "object",
    "required": ["name", "fluids", "walls", "blocks", "time"],
    "additionalProperties": False,
    "properties": {
        "name": {"type": "string", "pattern": "^[A-Za-z0-9_.-]+$"},
        "description": {"type": "string"},
        "dx": {"type": "number"},
        "gravity": _point,
        "free_surface": {"type": "boolean"},
        "fluids": {
            "type": "object",
            "minProperties": 1,
            "additionalProperties": {
                "type": "object",
                "required": ["density"],
                "additionalProperties": False,
                "properties": {"density": {"type": "number"}, "viscosity": {"type": "number"}},
            },
        },
        "walls": {"type": "array", "minItems": 1, "items": _shape},
        "blocks": {
            "type": "array",
            "minItems": 1,
            "items": {
                "type": "object",
                "required": ["fluid"],
                "additionalProperties": False,
                "properties": {"fluid": {"type": "string"}, "box": _box, "polygon": _polygon},
                "oneOf": [{"required": ["box"]}, {"required": ["polygon"]}],
            },
        },
        "turbulence": {
            "type": "object",
            "additionalProperties": False,
            "properties": {"model": {"type": "string"}, "cs": {"type": "number"}},
        },
        "time": {
            "type": "object",
            "required": ["end"],
            "additionalProperties": False,
            "properties": {
                "end": {"type": "number"},
                "output_interval": {"type": "number"},
                "snapshots": {"type": "array", "items": {"type": "number"}},
            },
        },
        "numerics": {"type": "object", "additionalProperties": False,
                     "properties": _numerics_props},
        "domain": {"type": "object", "additionalProperties": False,
                   "properties": {"top_margin": {"type": "number"},
                                  "lost_volume_limit": {"type": "number"}}},
    },
}


@dataclass(frozen=True)
class Fluid:
    """One fluid: name, rest density (kg/m^3), kinematic viscosity (m^2/s)."""

    name: str
    density: float
    viscosity: float = 1.0e-6


@dataclass(frozen=True)
class Shape:
    """A closed polygon (first vertex repeated last), m. Boxes are stored as polygons."""

    vertices: tuple

    def array(self) -> np.ndarray:
        return np.asarray(self.vertices, dtype=float)

    def bounds(self):
        v = self.array()
        return v[:, 0].min(), v[:, 1].min(), v[:, 0].max(), v[:, 1].max()


@dataclass(frozen=True)
class Block:
    fluid: int
    shape: Shape


@dataclass(frozen=True)
class Scene:
    """A validated scene. Frozen: derived run figures live elsewhere, never back in here."""

    name: str
    fluids: tuple
    walls: tuple
    blocks: tuple
    t_end: float
    output_interval: float
    snapshots: tuple = ()
    gravity: tuple = (0.0, -9.81)
    free_surface: bool = True
    turbulence_model: str = "sps"
    cs: float = SMAGORINSKY_CS
    dx: float = 0.01
    description: str = ""
    numerics: Numerics = field(default_factory=Numerics)
    source_file: str = ""
    domain_top_margin: float = 1.0
    lost_volume_limit: float = 1.0e-3

    def fluid_area(self) -> float:
        """Area the fluid blocks fill at the start, m^2 (per metre of span)."""
        return float(sum(abs(_signed_area(b.shape.array())) for b in self.blocks))

    def tank_bounds(self) -> tuple:
        """(xmin, ymin, xmax, ymax) of the walls, m."""
        xs = [b for s in self.walls for b in s.bounds()]
        return min(xs[0::4]), min(xs[1::4]), max(xs[2::4]), max(xs[3::4])

    def domain(self) -> tuple:
        """(xmin, ymin, xmax, ymax) a fluid particle may occupy, m: the tank's walls extended
        upwards by ``domain_top_margin`` (scene key ``domain: {top_margin: ...}``, default
        1 m), so a splash or a run-up above the wall tops but between the walls is still in
        the tank; past a wall's outer face, below the bed or above that top it is not.

        A fluid particle that leaves it is removed from the flow and counted; the run stops
        only when a fluid has lost more than ``lost_volume_limit`` of its starting volume
        (scene key ``domain: {lost_volume_limit: ...}``, a fraction, default 0.001)."""
        x0, y0, x1, y1 = self.tank_bounds()
        return x0, y0, x1, y1 + self.domain_top_margin

    def with_numerics(self, prefix: str = "--set ", **changes) -> Scene:
        """A copy with the numerical settings ``changes`` (names of
        :class:`~mfisph.defaults.Numerics`) applied and checked as a scene's own are;
        ``prefix`` names their source in an error."""
        import dataclasses

        if not changes:
            return self
        num = self.numerics.replace(**changes)
        check_numerics(num, prefix)
        new = dataclasses.replace(self, numerics=num)
        check_numerics_fit(new, prefix)
        return new

    def with_run_options(self, dx=None, turbulence=None, t_end=None,
                         output_interval=None) -> Scene:
        """A copy with command-line overrides applied and re-checked."""
        import dataclasses

        changes = {}
        if dx is not None:
            changes["dx"] = _positive(dx, "dx")
        if t_end is not None:
            changes["t_end"] = _positive(t_end, "t_end")
        if output_interval is not None:
            changes["output_interval"] = _positive(output_interval, "output_interval")
        if turbulence is not None:
            if turbulence == "off":
                changes["turbulence_model"] = "none"
            elif turbulence == "on":
                changes["turbulence_model"] = "sps"
                if self.cs == 0.0:
                    changes["cs"] = SMAGORINSKY_CS
            else:
                raise SceneError(f"turbulence must be 'on' or 'off', got {turbulence!r}")
        new = dataclasses.replace(self, **changes)
        check_geometry(new)
        return new


POSITIVE_NUMERICS = ("h_over_dx", "cfl", "visc_factor", "force_factor", "dt_max", "dt_min",
                     "ppe_rtol", "ppe_maxiter", "ppe_rebuild_every", "free_surface_threshold",
                     "max_speed")


def check_numerics(numerics, prefix: str) -> None:
    """The value rules for :class:`~mfisph.defaults.Numerics`, wherever the values came from
    (a scene's ``numerics:`` or ``--set``); ``prefix`` names the source in the message."""
    from mfisph.defaults import CHOICES

    for key, choices in CHOICES.items():
        if getattr(numerics, key) not in choices:
            raise SceneError(f"{prefix}{key}: {getattr(numerics, key)!r} is not one of "
                             f"{', '.join(choices)}")
    for key in POSITIVE_NUMERICS:
        _positive(getattr(numerics, key), f"{prefix}{key}")
    _fraction(numerics.ppe_amg_theta, f"{prefix}ppe_amg_theta")


def _positive(value, key):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SceneError(f"{key} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v <= 0.0:
        raise SceneError(f"{key} must be positive and finite, got {value!r}")
    return v


def _fraction(value, key):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise SceneError(f"{key} must be a number, got {value!r}") from None
    if not math.isfinite(v) or not 0.0 <= v <= 1.0:
        raise SceneError(f"{key} must be a fraction between 0 and 1, got {value!r}")
    return v


def _finite(value, key):
    v = float(value)
    if not math.isfinite(v):
        raise SceneError(f"{key} must be finite, got {value!r}")
    return v


def _shape_from(item, where) -> Shape:
    if "box" in item:
        (x0, y0), (x1, y1) = item["box"]
        for k, c in enumerate((x0, y0, x1, y1)):
            _finite(c, f"{where}.box[{k}]")
        if not (x1 > x0 and y1 > y0):
            raise SceneError(f"{where}.box must be [[xmin, ymin], [xmax, ymax]] with "
                             f"xmax > xmin and ymax > ymin, got {item['box']}")
        verts = ((x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0))
    else:
        pts = [tuple(_finite(c, f"{where}.polygon") for c in p) for p in item["polygon"]]
        if pts[0] != pts[-1]:
            raise SceneError(f"{where}.polygon does not close: the last vertex {list(pts[-1])} "
                             f"must repeat the first {list(pts[0])}")
        verts = tuple(pts)
        if abs(_signed_area(np.asarray(verts))) <= 0.0:
            raise SceneError(f"{where}.polygon has zero area")
    return Shape(verts)


def _signed_area(v):
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))


def scene_from_dict(data: dict, source: str = "<dict>") -> Scene:
    """Validate a scene mapping (as read from YAML) and build a :class:`Scene`."""
    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene must be a YAML mapping, got {type(data).__name__}")
    validator = jsonschema.Draft202012Validator(SCENE_SCHEMA)
    errors = sorted(validator.iter_errors(data), key=lambda e: (len(e.path), list(e.path)))
    if errors:
        e = errors[0]
        path = ".".join(str(p) for p in e.absolute_path) or "(top level)"
        msg = e.message
        if e.validator == "additionalProperties":
            msg = msg.replace("Additional properties are not allowed", "unknown key(s)")
        elif e.validator == "oneOf":
            msg = "needs exactly one of 'box' or 'polygon'"
        raise SceneError(f"{source}: {path}: {msg}")

    names = list(data["fluids"])
    fluids = []
    for name in names:
        spec = data["fluids"][name]
        fluids.append(Fluid(name, _positive(spec["density"], f"fluids.{name}.density"),
                            _positive(spec.get("viscosity", 1.0e-6),
                                      f"fluids.{name}.viscosity")))
    walls = tuple(_shape_from(w, f"walls[{i}]") for i, w in enumerate(data["walls"]))
    blocks = []
    for i, b in enumerate(data["blocks"]):
        if b["fluid"] not in names:
            raise SceneError(f"{source}: blocks[{i}].fluid: unknown fluid {b['fluid']!r} "
                             f"(scene fluids: {', '.join(names)})")
        blocks.append(Block(names.index(b["fluid"]), _shape_from(b, f"blocks[{i}]")))
    t = data["time"]
    t_end = _positive(t["end"], "time.end")
    interval = _positive(t.get("output_interval", t_end / 50.0), "time.output_interval")
    snaps = tuple(sorted(_positive(s, "time.snapshots") if s != 0 else 0.0
                         for s in t.get("snapshots", [])))
    turb = data.get("turbulence", {})
    model = turb.get("model", "sps")
    if model not in ("sps", "none"):
        raise SceneError(f"{source}: turbulence.model: unknown turbulence model {model!r} "
                         "(known: sps, none)")
    cs = float(turb.get("cs", SMAGORINSKY_CS))
    if not math.isfinite(cs) or cs < 0:
        raise SceneError(f"{source}: turbulence.cs must be >= 0 and finite, got {cs}")
    g = tuple(_finite(c, "gravity") for c in data.get("gravity", (0.0, -9.81)))
    try:
        numerics = Numerics().replace(**data.get("numerics", {}))
    except TypeError as exc:  # pragma: no cover - the schema catches unknown keys first
        raise SceneError(f"{source}: numerics: {exc}") from None
    check_numerics(numerics, "numerics.")
    scene = Scene(
        name=data["name"], description=data.get("description", ""), fluids=tuple(fluids),
        walls=walls, blocks=tuple(blocks), t_end=t_end, output_interval=interval,
        snapshots=snaps, gravity=g, free_surface=bool(data.get("free_surface", True)),
        turbulence_model=model, cs=cs,
        dx=_positive(data.get("dx", 0.01), "dx"), numerics=numerics, source_file=source,
        domain_top_margin=_positive(data.get("domain", {}).get("top_margin", 1.0),
                                    "domain.top_margin"),
        lost_volume_limit=_fraction(data.get("domain", {}).get("lost_volume_limit", 1.0e-3),
                                    "domain.lost_volume_limit"))
    try:
        check_geometry(scene)
    except SceneError as exc:
        raise SceneError(f"{source}: {exc}") from None
    return scene


def load_scene(path) -> Scene:
    """Read and validate a scene YAML file."""
    p = Path(path)
    if not p.is_file():
        raise SceneError(f"scene file not found: {p}")
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        raise SceneError(f"{p}: not valid YAML{where}: {getattr(exc, 'problem', exc)}") from None
    except UnicodeDecodeError:
        raise SceneError(f"{p}: not a text file") from None
    return scene_from_dict(data, str(p))


MAX_LATTICE_NODES = 2.0e7
"""Largest tank lattice (solid + fluid nodes) accepted: ~10 GB of particle arrays and
neighbour lists, about what this 24 GB machine can run."""


def check_numerics_fit(scene: Scene, prefix: str = "numerics.") -> None:
    """Rules between the numerics and the scene: ``projection = exact`` needs a free surface
    (in a closed box its pressure level has no stable anchor yet; ``docs/results.md``)."""
    if scene.numerics.projection == "exact" and not scene.free_surface:
        raise SceneError(f"{prefix}projection: 'exact' needs a free surface "
                         f"(free_surface: true); a closed box takes 'compact'")


def check_geometry(scene: Scene) -> None:
    """Geometric rules the schema cannot express, at the scene's dx.

    Blocks must not overlap each other or any wall, each must hold at least one particle,
    and the tank must be at least a few particles wide.
    """
    from mfisph.case.particles import lattice_in_shape, points_in_shape

    check_numerics_fit(scene)
    dx = scene.dx
    xmin, ymin, xmax, ymax = scene.tank_bounds()
    nodes = (xmax - xmin) * (ymax - ymin) / (dx * dx)
    if nodes > MAX_LATTICE_NODES:
        raise SceneError(f"dx = {dx:g} m puts ~{nodes:.3g} lattice nodes in the tank, more "
                         f"than the {MAX_LATTICE_NODES:.0e} one run can hold; use a larger dx")
    for i, b in enumerate(scene.blocks):
        bx0, by0, bx1, by1 = b.shape.bounds()
        if bx0 < xmin or bx1 > xmax or by0 < ymin or by1 > ymax:
            raise SceneError(f"blocks[{i}] lies outside the walls' extent")
    # Overlap tests on a lattice 4x finer than dx, offset from it, so shared edges don't count.
    for i, b in enumerate(scene.blocks):
        bx0, by0, bx1, by1 = b.shape.bounds()
        fine = max(dx / 4.0, math.sqrt((bx1 - bx0) * (by1 - by0) / 2.0e5))
        pts = lattice_in_shape(b.shape, fine, strict=True)
        if len(pts) == 0:
            continue
        for k, w in enumerate(scene.walls):
            if points_in_shape(pts, w, strict=True).any():
                raise SceneError(f"blocks[{i}] overlaps walls[{k}]")
        for j in range(i + 1, len(scene.blocks)):
            if points_in_shape(pts, scene.blocks[j].shape, strict=True).any():
                raise SceneError(f"blocks[{i}] overlaps blocks[{j}]")
    for i, b in enumerate(scene.blocks):
        if len(lattice_in_shape(b.shape, dx)) == 0:
            raise SceneError(f"dx = {dx} m is too large: blocks[{i}] holds no particle")
    if (xmax - xmin) < 4 * dx or (ymax - ymin) < 4 * dx:
        raise SceneError(f"dx = {dx} m is too large for a tank of "
                         f"{xmax - xmin:g} m x {ymax - ymin:g} m")
