"""Light on the head: ambient occlusion, a shadow map from the key light, and the shading itself.

* **Ambient occlusion** per vertex (Zhukov et al. 1998; here by visibility, as
  in Landis 2002): the share of directions over the vertex's hemisphere from
  which it is seen, from orthographic depth maps of the generic head in
  ``AO_DIRECTIONS`` directions, weighted by the cosine to the normal.  Measured
  once per process on the generic neutral -- and, for the mouth's inside, on
  the generic head with the jaw open, since that is when teeth and tongue show.
* **Cast shadows** by a shadow map (Williams 1978): the posed head rasterised
  along the key light; a pixel is in shadow where the map sees something nearer
  the light, its edge softened by a blur of a pixel or two in the image.
* **Shading** in linear light: wrapped Lambert diffuse from a key and a fill
  light, a sky/ground ambient scaled by the occlusion, Blinn-Phong specular
  with a Schlick-like rise at grazing angles, then the 2-D renderer's soft
  shoulder and sRGB gamma.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.data.simulate.render.look import Light, sample_light
from app.data.simulate.render3d.raster import rasterise

AO_DIRECTIONS = 64
AO_MAP_PX = 320              # depth-map size across the head for occlusion
AO_BIAS_MM = 1.0
SHADOW_MAP_PX = 384
SHADOW_BIAS_MM = 1.2


def sphere_directions(n: int) -> np.ndarray:
    """``n`` unit vectors spread evenly over the sphere (a Fibonacci lattice)."""
    k = np.arange(n) + 0.5
    z = 1.0 - 2.0 * k / n
    phi = np.pi * (1.0 + 5 ** 0.5) * k
    r = np.sqrt(1.0 - z * z)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _frame(direction: np.ndarray) -> np.ndarray:
    """Rows: two axes across ``direction`` and the direction itself (an orthonormal basis)."""
    d = direction / np.linalg.norm(direction)
    helper = np.array([0.0, 1.0, 0.0]) if abs(d[1]) < 0.9 else np.array([1.0, 0.0, 0.0])
    a = np.cross(helper, d)
    a /= np.linalg.norm(a)
    return np.vstack([a, np.cross(d, a), d])


@dataclass(frozen=True)
class DepthMap:
    """An orthographic view along ``direction``: the nearest depth (along it) at each pixel."""

    frame: np.ndarray        # (3, 3) rows: image x axis, image y axis, direction towards the viewer
    origin: np.ndarray       # (2,) mm at pixel (0, 0)
    scale: float             # pixels per mm
    depth: np.ndarray        # (size, size) float32, -inf where nothing is seen

    def look_up(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(depth of the points along the direction, the map's depth at their pixels)``."""
        local = np.asarray(points, dtype=np.float64) @ self.frame.T
        px = np.round((local[:, :2] - self.origin) * self.scale).astype(np.intp)
        size = self.depth.shape[0]
        inside = np.all((px >= 0) & (px < size), axis=1)
        seen = np.full(len(points), -np.inf, np.float32)
        seen[inside] = self.depth[px[inside, 1], px[inside, 0]]
        return local[:, 2], seen


def depth_map(vertices: np.ndarray, triangles: np.ndarray, direction: np.ndarray, size: int,
              framed: np.ndarray | None = None) -> DepthMap:
    """Rasterise ``triangles`` of ``vertices`` as seen from far along ``direction`` (both sides),
    the map just covering the vertices ``framed`` (indices; default all).  Seen along parallel
    rays, only what lies over a point can hide it, so a map framed on some points is exact
    for them, and sharper."""
    frame = _frame(np.asarray(direction, dtype=float))
    local = np.asarray(vertices, dtype=np.float64) @ frame.T
    region = local if framed is None else local[framed]
    lo, hi = region[:, :2].min(0) - 1.0, region[:, :2].max(0) + 1.0
    scale = (size - 1) / float((hi - lo).max())
    xy = (local[:, :2] - lo) * scale
    cover = rasterise(xy, local[:, 2], triangles, (size, size), cull_back=False)
    z = cover.interpolate_vertices(local[:, 2:3].astype(np.float32), triangles)[:, 0]
    return DepthMap(frame, lo, scale, cover.image(z, background=-np.inf))


def vertex_occlusion(vertices: np.ndarray, normals: np.ndarray, triangles: np.ndarray,
                     receivers: np.ndarray | None = None, directions: int = AO_DIRECTIONS,
                     size: int = AO_MAP_PX, bias_mm: float = AO_BIAS_MM) -> np.ndarray:
    """Occlusion in [0, 1] (1 open to the sky, 0 enclosed; see the module docstring) of the
    vertices ``receivers`` (indices; default all), the maps framed on them."""
    receivers = np.arange(len(vertices)) if receivers is None else np.asarray(receivers)
    points, n = vertices[receivers], normals[receivers]
    seen = np.zeros(len(receivers))
    total = np.zeros(len(receivers))
    for d in sphere_directions(directions):
        weight = np.clip(n @ d, 0.0, None)
        own, nearest = depth_map(vertices, triangles, d, size, receivers).look_up(points)
        seen += weight * (own >= nearest - bias_mm)
        total += weight
    return (seen / np.maximum(total, 1e-9)).astype(np.float32)


@dataclass(frozen=True)
class Lights:
    """The key light (the 2-D renderer's ``Light``), a weaker fill from the other side, the sky's
    share of the ambient light (the rest comes from below, darker), the skin's specular."""

    key: Light
    fill_direction: np.ndarray
    fill: np.ndarray
    sky: float
    cast_shadows: bool


def sample_lights(rng: np.random.Generator) -> Lights:
    key = sample_light(rng)
    d = key.direction * np.array([-1.0, 1.0, 1.0]) + np.array([0.0, 0.3, 0.4]) * rng.uniform(0.0, 1.0)
    fill = key.diffuse * rng.uniform(0.05, 0.4)
    return Lights(key, d / np.linalg.norm(d), fill.astype(np.float32), float(rng.uniform(0.55, 0.9)),
                  bool(rng.random() < 0.75))


def shadow_factor(points: np.ndarray, shadow: DepthMap) -> np.ndarray:
    """(K,) float32: 1 where the key light reaches a point, 0 where the map sees something nearer
    the light (the caller softens the edge)."""
    own, nearest = shadow.look_up(points)
    return (own >= nearest - SHADOW_BIAS_MM).astype(np.float32)


def shade(albedo: np.ndarray, normals: np.ndarray, view: np.ndarray, occlusion: np.ndarray,
          specular: np.ndarray, shininess: np.ndarray, lights: Lights, lit: np.ndarray | None) -> np.ndarray:
    """sRGB colours (K, 3) in [0, 1] of surface points under ``lights``.

    ``albedo`` sRGB (K, 3); ``normals``, ``view`` (towards the camera) unit (K, 3) in the
    camera's frame (x right, y down, z towards the viewer); ``occlusion`` (K,) 1 = open;
    ``specular`` strength and ``shininess`` (K,); ``lit`` (K,) the shadow factor or None.
    """
    key = lights.key
    base = np.clip(albedo, 0.0, 1.0).astype(np.float32) ** 2.2
    ndl = normals @ key.direction.astype(np.float32)
    diffuse = np.clip((ndl + key.wrap) / (1.0 + key.wrap), 0.0, 1.0)
    if lit is not None:
        diffuse = diffuse * (1.0 - key.shadow * (1.0 - lit))
    fill = np.clip(normals @ lights.fill_direction.astype(np.float32), 0.0, 1.0)
    up = -normals[:, 1]                                    # y is down
    ambient = (lights.sky * (0.5 + 0.5 * up) + (1.0 - lights.sky) * (0.5 - 0.5 * up)) * occlusion
    light = (key.ambient[None] * ambient[:, None] + key.diffuse[None] * (diffuse * np.sqrt(occlusion))[:, None]
             + lights.fill[None] * (fill * occlusion)[:, None])
    out = base * light
    half = key.direction[None] + view
    half /= np.linalg.norm(half, axis=1, keepdims=True) + 1e-9
    ndh = np.clip((normals * half).sum(1), 0.0, 1.0)
    grazing = 1.0 + 2.0 * (1.0 - np.clip((normals * view).sum(1), 0.0, 1.0)) ** 5
    spec = specular * key.specular * grazing * ndh ** shininess * (ndl > 0)
    if lit is not None:
        spec = spec * lit
    out += spec[:, None] * key.diffuse[None]
    out = out / (1.0 + 0.35 * out)                          # a soft shoulder, as film and phones have
    return np.clip(out * 1.35, 0.0, 1.0) ** (1 / 2.2)
