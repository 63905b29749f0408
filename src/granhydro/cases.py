"""Case files: TOML -> validated plain data.  No physics here.

A case has sections ``[mixture]`` (dim, mass_ratio, size_ratio, alpha, x1) and ``[scene]``
(kind and its options).  Every key is checked (type, range, unknown keys with a did-you-mean
suggestion); errors are :class:`CaseError` with a one-line message naming the key.
"""

from __future__ import annotations

import difflib
import pathlib
import tomllib
from dataclasses import dataclass

from .kinetic.mixture import APPROXIMATIONS, DRIVINGS, Mixture, ParameterError

__all__ = ["CaseError", "Case", "load_case", "parse_override", "apply_overrides", "mixture_from_section"]


class CaseError(ValueError):
    """Invalid case file, key or override (message is one line and names the key)."""


MIXTURE_KEYS = {"dim": int, "mass_ratio": float, "size_ratio": float, "alpha": (float, list), "x1": float}
SCENES = {
    "transport": {"kind": str, "driving": str, "approximation": str},
}
TOP_SECTIONS = {"mixture", "scene", "output"}
OUTPUT_KEYS = {"figures": bool}


@dataclass(frozen=True)
class Case:
    path: str
    data: dict

    @property
    def mixture(self) -> Mixture:
        return mixture_from_section(self.data["mixture"])

    @property
    def scene(self) -> dict:
        return self.data["scene"]


def _suggest(key: str, allowed) -> str:
    close = difflib.get_close_matches(key, list(allowed), n=1)
    return f" (did you mean '{close[0]}'?)" if close else f" (allowed: {', '.join(sorted(allowed))})"


def _check_type(where: str, value, typ):
    types = typ if isinstance(typ, tuple) else (typ,)
    if float in types and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if any(isinstance(value, t) and not (t is int and isinstance(value, bool)) for t in types):
        return value
    names = " or ".join("number" if t is float else ("integer" if t is int else t.__name__) for t in types)
    raise CaseError(f"{where} must be a {names}, got {value!r}")


def mixture_from_section(sec: dict) -> Mixture:
    """Validated :class:`Mixture` from a ``[mixture]`` table."""
    alpha = sec.get("alpha", 1.0)
    try:
        if isinstance(alpha, list):
            if len(alpha) != 3:
                raise CaseError(f"mixture.alpha as a list must be [alpha11, alpha22, alpha12], got {alpha!r}")
            a = [_check_type("mixture.alpha[]", v, float) for v in alpha]
            return Mixture.create(dim=sec.get("dim", 3), mass_ratio=sec.get("mass_ratio", 1.0),
                                  size_ratio=sec.get("size_ratio", 1.0), x_1=sec.get("x1", 0.5),
                                  alpha_11=a[0], alpha_22=a[1], alpha_12=a[2])
        return Mixture.create(dim=sec.get("dim", 3), mass_ratio=sec.get("mass_ratio", 1.0),
                              size_ratio=sec.get("size_ratio", 1.0), alpha=alpha, x_1=sec.get("x1", 0.5))
    except ParameterError as exc:
        msg = str(exc).replace("x_1", "x1")
        raise CaseError(f"mixture.{msg}") from None


def validate(data: dict) -> dict:
    for sec in data:
        if sec not in TOP_SECTIONS:
            raise CaseError(f"unknown section [{sec}]{_suggest(sec, TOP_SECTIONS)}")
    if "mixture" not in data:
        raise CaseError("missing section [mixture]")
    mix = data["mixture"]
    for key, value in mix.items():
        if key not in MIXTURE_KEYS:
            raise CaseError(f"unknown key mixture.{key}{_suggest(key, MIXTURE_KEYS)}")
        mix[key] = _check_type(f"mixture.{key}", value, MIXTURE_KEYS[key])
    mixture_from_section(mix)
    scene = data.setdefault("scene", {"kind": "transport"})
    kind = scene.get("kind", "transport")
    if kind not in SCENES:
        raise CaseError(f"scene.kind {kind!r} is not known{_suggest(str(kind), SCENES)}")
    for key, value in scene.items():
        if key not in SCENES[kind]:
            raise CaseError(f"unknown key scene.{key}{_suggest(key, SCENES[kind])}")
        scene[key] = _check_type(f"scene.{key}", value, SCENES[kind][key])
    scene.setdefault("kind", kind)
    scene.setdefault("driving", "free")
    scene.setdefault("approximation", "maxwellian")
    if scene["driving"] not in DRIVINGS:
        raise CaseError(f"scene.driving must be one of {', '.join(DRIVINGS)}, got {scene['driving']!r}")
    if scene["approximation"] not in APPROXIMATIONS:
        raise CaseError(f"scene.approximation must be one of {', '.join(APPROXIMATIONS)}, "
                        f"got {scene['approximation']!r}")
    out = data.setdefault("output", {})
    for key, value in out.items():
        if key not in OUTPUT_KEYS:
            raise CaseError(f"unknown key output.{key}{_suggest(key, OUTPUT_KEYS)}")
        out[key] = _check_type(f"output.{key}", value, OUTPUT_KEYS[key])
    return data


def parse_override(text: str) -> tuple[str, str, object]:
    """'section.key=value' with value parsed as a TOML value (bare words become strings)."""
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise CaseError(f"--set expects section.key=value, got {text!r}")
    lhs, rhs = text.split("=", 1)
    section, key = lhs.strip().split(".", 1)
    try:
        value = tomllib.loads(f"v = {rhs.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = rhs.strip()
    return section, key, value


def apply_overrides(data: dict, overrides) -> dict:
    for text in overrides or ():
        section, key, value = parse_override(text)
        data.setdefault(section, {})[key] = value
    return data


def load_case(path, overrides=()) -> Case:
    p = pathlib.Path(path)
    if not p.is_file():
        raise CaseError(f"case file not found: {path}")
    try:
        data = tomllib.loads(p.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{path}: TOML syntax error: {exc}") from None
    apply_overrides(data, overrides)
    return Case(str(p), validate(data))
