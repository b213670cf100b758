"""The FACS action units by number, with their names (Ekman, Friesen & Hager, FACS manual, 2002)."""

from __future__ import annotations

AU_NAMES = {
    1: "inner brow raiser", 2: "outer brow raiser", 4: "brow lowerer", 5: "upper lid raiser",
    6: "cheek raiser", 7: "lid tightener", 9: "nose wrinkler", 10: "upper lip raiser",
    11: "nasolabial deepener", 12: "lip corner puller", 13: "cheek puffer", 14: "dimpler",
    15: "lip corner depressor", 16: "lower lip depressor", 17: "chin raiser", 18: "lip pucker",
    20: "lip stretcher", 22: "lip funneler", 23: "lip tightener", 24: "lip pressor", 25: "lips part",
    26: "jaw drop", 27: "mouth stretch", 28: "lip suck", 41: "lid droop", 42: "slit", 43: "eyes closed",
    44: "squint", 45: "blink", 46: "wink",
}


def au_label(number: int) -> str:
    """``AU12 lip corner puller``."""
    name = AU_NAMES.get(int(number))
    return f"AU{int(number)}" + (f" {name}" if name else "")
