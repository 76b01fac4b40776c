"""Probe cases of the bundled files (hdm_mj.resources): scenes and studies by name, ``hdm-mj
examples`` into a folder that is not empty or is a file (read by tools/probe_bad_inputs.py, which
calls :func:`register`)."""

from __future__ import annotations


def _load_scene(spec):
    def call(_tmp):
        from hdm_mj.mj import load_scene

        return load_scene(spec)

    return call


def _load_study(spec):
    def call(_tmp):
        from hdm_mj.study import load_study

        return load_study(spec)

    return call


def register(probe) -> None:
    probe.add_cli("simulate: a bundled scene's name misspelt", ["simulate", "powertrain_idel", "--duration", "0.1"],
                  "powertrain_idel", "no such file", "powertrain_idle, quarter_powertrain, rig")
    probe.add_cli("modes: a scene path that does not exist", ["modes", "{tmp}/scenes/powertrain_idle.xml"],
                  "scenes/powertrain_idle.xml", "no such file", "bundled")
    probe.add_cli("study: a bundled study's name misspelt", ["study", "decouple6dof", "--out", "{tmp}/o"],
                  "decouple6dof", "decouple_6dof")
    probe.add_cli("examples: into a folder that is not empty", ["examples", "{tmp}"], "not empty", "--force",
                  files={"notes.txt": "mine"})
    probe.add_cli("examples: onto a file", ["examples", "{tmp}/notes.txt"], "notes.txt", "not a folder",
                  files={"notes.txt": "mine"})
    probe.add_api("load_scene: a number for the scene", _load_scene(3), "scene = 3", "bundled")
    probe.add_api("load_study: None for the study", _load_study(None), "study = None", "decouple_6dof")
