"""Bad-input probe cases of FE identification (``hdm-mj fe``), issue 24: degenerate outlines, a
spring-only part (no decoupler contact), a stroke under 6 mm, an upper chamber with half a contact
stage. Loaded by ``tools/probe_bad_inputs.py`` (``register(probe)``)."""

from __future__ import annotations

import re

SCHEMATIC = "hdm_mj/fe/data/schematic_hdm.toml"


def _schematic(probe) -> str:
    return (probe.ROOT / SCHEMATIC).read_text(encoding="utf-8")


def _with_decoupler_outline(text: str, rows: str) -> str:
    start = text.index("[parts.decoupler]")
    a = text.index("outline = [", start)
    b = text.index("\n]\n", a) + 3
    return text[:a] + f"outline = [{rows}]\n" + text[b:]


def _without_decoupler(text: str) -> str:
    """The schematic mount less its decoupler (and the decoupler's cage planes): a spring-only
    upper chamber, coarser meshes so the probe's FE run stays in seconds."""
    start = text.index("[parts.decoupler]")
    text = text[:start] + text[text.index("\n]\n", start) + 3:]
    for plane in ("cage_top", "cage_bottom"):
        text = re.sub(rf"\[contacts\.{plane}\].*?\n\n", "", text, flags=re.S)
    return (text.replace('mesh_size = "2 mm"', 'mesh_size = "4 mm"').replace('mesh_size = "1 mm"', 'mesh_size = "2 mm"')
            .replace("volume_increments = 12", "volume_increments = 4"))


def register(probe) -> None:
    text = _schematic(probe)
    run = ["fe", "{tmp}/g.toml", "--out", "{tmp}/o", "--no-figures"]
    probe.add_cli("fe: a decoupler outline of collinear points", run, "g.toml", "parts.decoupler.outline",
                  "one line", "[10, -20]",
                  files={"g.toml": _with_decoupler_outline(
                      text, '[10, -20, "wetted"], [20, -20, "fixed"], [30, -20, "fixed"]')})
    probe.add_cli("fe: a decoupler outline that doubles back on itself", run, "g.toml",
                  "parts.decoupler.outline'[2]", "[30, -8]",
                  files={"g.toml": _with_decoupler_outline(
                      text, '[0, -21.5, "free"], [30, -21.5, "fixed"], [30, -8, "wetted"], [30, -15, "wetted"], '
                            '[0, -8, "axis"]')})
    spring_only = _without_decoupler(text)
    probe.add_cli("fe: a spring-only part bearing on the track body at its top preload", run, expect=probe.ACCEPT,
                  files={"g.toml": spring_only.replace('preloads = ["0 N", "800 N", "1200 N", "1400 N"]',
                                                       'preloads = ["0 N", "800 N", "2500 N"]')})
    probe.add_cli("fe: a stroke of 4 mm", run, expect=probe.ACCEPT,
                  files={"g.toml": spring_only.replace('stroke = "16 mm"', 'stroke = "4 mm"')
                         .replace('preloads = ["0 N", "800 N", "1200 N", "1400 N"]', 'preloads = ["0 N", "300 N"]')})
    probe.add_mount("identified: contact_volume without stiffness_added_contact",
                    probe.edit(probe.WANG, "stiffness_added_contact = { values = [23.69, 27.35, 28.99, 29.73], "
                                           'unit = "Pa/mm^3" }\n', ""),
                    "contact_volume", "stiffness_added_contact")
