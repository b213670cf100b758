"""A rendered person's appearance: colours, hair style, makeup, glasses, light and camera effects.

Every choice is drawn from wide, mostly uniform ranges (domain randomisation):
the renders only need to span the look of real photos, not to match any one
set.  Colours are sRGB in BGR order (OpenCV's), values in 0..1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# sRGB as RGB; converted to BGR on use.  Skin from very light to very dark.
SKIN_RGB = np.array([[0.96, 0.82, 0.72], [0.90, 0.72, 0.60], [0.80, 0.60, 0.46],
                     [0.64, 0.45, 0.32], [0.46, 0.30, 0.20], [0.30, 0.19, 0.12]])
HAIR_RGB = np.array([[0.05, 0.04, 0.04], [0.14, 0.09, 0.06], [0.28, 0.18, 0.11], [0.45, 0.32, 0.20],
                     [0.72, 0.58, 0.38], [0.55, 0.26, 0.12], [0.52, 0.50, 0.48], [0.85, 0.84, 0.80]])
HAIR_P = np.array([0.24, 0.24, 0.18, 0.1, 0.08, 0.04, 0.07, 0.05])
IRIS_RGB = np.array([[0.20, 0.11, 0.06], [0.36, 0.22, 0.11], [0.42, 0.36, 0.20], [0.30, 0.40, 0.26],
                     [0.32, 0.46, 0.62], [0.46, 0.52, 0.58]])
IRIS_P = np.array([0.35, 0.25, 0.1, 0.08, 0.14, 0.08])


def bgr(rgb) -> np.ndarray:
    return np.asarray(rgb, np.float32)[..., ::-1].copy()


def _jitter(rng, colour, amount):
    return np.clip(np.asarray(colour) * (1.0 + amount * rng.standard_normal(3)), 0.0, 1.0)


@dataclass
class Look:
    skin: np.ndarray
    hair: np.ndarray
    brow: np.ndarray
    iris: np.ndarray
    lips: np.ndarray
    sclera: np.ndarray
    brow_density: float
    lash_weight: float
    crease: bool
    hair_style: str          # bald, short, medium, long
    fringe: float            # 0 none .. 1 down to the brows
    hairline_mm: float       # hairline height above the brows
    beard: str               # none, stubble, moustache, beard
    glasses: str             # none, clear, dark
    age: float               # 0 young .. 1 old (wrinkles)
    makeup: bool
    ears_visible: bool


def sample_look(rng: np.random.Generator, sex: float) -> Look:
    t = rng.beta(1.4, 2.2) * (len(SKIN_RGB) - 1)
    i = int(np.floor(t))
    j = min(i + 1, len(SKIN_RGB) - 1)
    skin_rgb = SKIN_RGB[i] + (t - i) * (SKIN_RGB[j] - SKIN_RGB[i])
    # Hue: redder or more olive/yellow.
    skin_rgb = skin_rgb * np.array([1.0, 1.0 + 0.05 * rng.standard_normal(), 1.0 + 0.08 * rng.standard_normal()])
    skin_rgb = _jitter(rng, skin_rgb, 0.04)
    age = float(rng.beta(1.5, 3.0))
    hair_idx = rng.choice(len(HAIR_RGB), p=HAIR_P)
    if age > 0.65 and rng.random() < 0.6:
        hair_idx = rng.choice([6, 7])
    hair_rgb = _jitter(rng, HAIR_RGB[hair_idx], 0.12)
    brow_rgb = _jitter(rng, np.minimum(hair_rgb, 0.4) * rng.uniform(0.45, 0.95), 0.1)
    if hair_idx >= 6:
        brow_rgb = _jitter(rng, rng.uniform(0.15, 0.5) * np.ones(3), 0.05)
    # Brows are thin hair over skin: in a photo they are often only a little darker than the skin.
    brow_rgb = brow_rgb + rng.uniform(0.0, 0.6) * (skin_rgb * 0.6 - brow_rgb)
    male = sex > 0
    lips_rgb = skin_rgb * np.array([1.0, 0.76, 0.78]) * rng.uniform(0.72, 0.98)
    makeup = (not male) and rng.random() < 0.4
    if makeup and rng.random() < 0.6:
        lipstick = np.array([rng.uniform(0.5, 0.85), rng.uniform(0.1, 0.35), rng.uniform(0.15, 0.4)])
        lips_rgb = 0.4 * lips_rgb + 0.6 * lipstick
    if male:
        styles, probs = ["bald", "short", "medium", "long"], [0.12, 0.62, 0.2, 0.06]
    else:
        styles, probs = ["bald", "short", "medium", "long"], [0.01, 0.14, 0.3, 0.55]
    style = str(rng.choice(styles, p=probs))
    beard = "none"
    if male:
        beard = str(rng.choice(["none", "stubble", "moustache", "beard"], p=[0.6, 0.2, 0.07, 0.13]))
    g = rng.random()
    glasses = "none" if g < 0.84 else ("clear" if g < 0.96 else "dark")
    return Look(
        skin=bgr(skin_rgb), hair=bgr(hair_rgb), brow=bgr(brow_rgb),
        iris=bgr(_jitter(rng, IRIS_RGB[rng.choice(len(IRIS_RGB), p=IRIS_P)], 0.1)),
        lips=bgr(np.clip(lips_rgb, 0, 1)),
        sclera=bgr(_jitter(rng, np.array([0.86, 0.82, 0.78]) * rng.uniform(0.6, 1.0), 0.05)),
        brow_density=float(rng.uniform(0.2, 0.9) * (1.15 if male else 1.0)),
        lash_weight=float(rng.uniform(0.55, 1.0) + (0.4 if makeup else 0.0)),
        crease=bool(rng.random() < 0.85),
        hair_style=style,
        fringe=float(rng.uniform(0.0, 1.0)) if rng.random() < 0.25 else 0.0,
        hairline_mm=float(rng.uniform(42.0, 68.0) + (15.0 if (male and age > 0.5 and rng.random() < 0.5) else 0)),
        beard=beard, glasses=glasses, age=age, makeup=makeup,
        ears_visible=bool(style in ("bald", "short") or rng.random() < 0.3),
    )


@dataclass
class Light:
    direction: np.ndarray     # unit vector towards the light, camera frame (x right, y down, z to viewer)
    diffuse: np.ndarray       # BGR intensity
    ambient: np.ndarray
    specular: float
    shininess: float
    wrap: float
    shadow: float             # strength of cast shadows


def sample_light(rng: np.random.Generator) -> Light:
    azimuth = rng.normal(0.0, 45.0)
    elevation = rng.normal(25.0, 20.0)
    az, el = np.radians([azimuth, elevation])
    d = np.array([np.sin(az) * np.cos(el), -np.sin(el), np.cos(az) * np.cos(el)])
    if d[2] < 0.15:
        d[2] = 0.15
    d /= np.linalg.norm(d)
    temperature = rng.normal(0.0, 0.08)   # + warm, - cool
    tint = np.array([1.0 - temperature, 1.0, 1.0 + temperature])   # BGR
    strength = rng.uniform(0.6, 1.2)
    ambient = rng.uniform(0.1, 0.45)
    amb_tint = tint * (1.0 + 0.05 * rng.standard_normal(3))
    return Light(direction=d, diffuse=(strength * tint).astype(np.float32),
                 ambient=(ambient * amb_tint).astype(np.float32),
                 specular=float(rng.uniform(0.0, 0.35)), shininess=float(rng.uniform(6.0, 30.0)),
                 wrap=float(rng.uniform(0.0, 0.4)), shadow=float(rng.uniform(0.5, 0.9)))
