"""Probe cases of the study (``hdm-mj study``): its journal on --resume, the values and keys of a study
description, a byte-order mark, a design of experiments too large to run (read by
tools/probe_bad_inputs.py, which calls :func:`register`)."""

from __future__ import annotations

import json

#: a study of the bundled 6-DOF scene small enough to run in a probe case (a 3-level factorial)
SMALL = """name = "small"
scene = "{root}/scenes/powertrain_idle.xml"
evaluator = "rigid"
crank_axis = [1, 0, 0]
hdm_rate = { frequency = "17.4 Hz", amplitude = "0.1 mm" }

[variables]
"m2.rate_z" = { lower = "40 N/mm", upper = "400 N/mm", tolerance = "10 %" }
"m3.angle_x" = { lower = "-30 deg", upper = "30 deg" }

[[objectives]]
quantity = "coupling_sum"

[[constraints]]
quantity = "frequency_max"
max = "40 Hz"

[doe]
method = "full_factorial"
levels = 3
"""

HEADER = {"study": "small", "digest": "0123456789abcdef", "variables": ["m2.rate_z", "m3.angle_x"],
          "quantities": ["coupling_sum", "frequency_max"]}


def _resume_journal(journal_text_or_bytes):
    """An API case: Journal(..., resume=True) on a file of the given content, with HEADER's study."""

    def call(tmp):
        from hdm_mj.record.study_results import Journal

        path = tmp / "evaluations.jsonl"
        if isinstance(journal_text_or_bytes, bytes):
            path.write_bytes(journal_text_or_bytes)
        else:
            path.write_text(journal_text_or_bytes)
        with Journal(path, header=HEADER, resume=True) as j:
            return len(j.rows)

    return call


def register(probe) -> None:
    edit = probe.edit
    small = SMALL
    study = ["study", "{tmp}/s.toml", "--out", "{tmp}/o", "--scheduler", "serial", "--no-progress"]
    resume = study + ["--resume"]

    # the journal read on --resume: a file that is not one (another tool's, binary, a folder)
    probe.add_cli("study: --resume on another tool's JSON lines", resume, "evaluations.jsonl", "journal",
                  files={"s.toml": small, "o/evaluations.jsonl": '[1, 2, 3]\n{"a": 1}\n'})
    probe.add_cli("study: --resume on a JSON object that is not a journal", resume, "evaluations.jsonl", "journal",
                  files={"s.toml": small, "o/evaluations.jsonl": '{"name": "x", "rows": []}\n'})
    probe.add_cli("study: --resume on a JSON string line", resume, "evaluations.jsonl", "journal",
                  files={"s.toml": small, "o/evaluations.jsonl": '"hello"\n'})
    probe.add_cli("study: --resume on a binary journal", resume, "evaluations.jsonl",
                  files={"s.toml": small, "o/evaluations.jsonl": b"\x89PNG\r\n\x1a\n\x00\xff\xfe\x00" * 8})
    probe.add_cli("study: --resume on a Latin-1 journal", resume, "evaluations.jsonl",
                  files={"s.toml": small, "o/evaluations.jsonl": '{"journal": "hdm-mj study", "study": "r\xe9"}\n'
                  .encode("latin-1")})
    probe.add_cli("study: --resume where the journal is a folder", resume, "evaluations.jsonl", "folder|directory",
                  files={"s.toml": small, "o/evaluations.jsonl/x": "x"})
    probe.add_cli("study: the journal's name is a folder (no --resume)", study, "evaluations.jsonl",
                  "folder|directory", files={"s.toml": small, "o/evaluations.jsonl/x": "x"})
    head = json.dumps({"journal": "hdm-mj study", **HEADER})
    probe.add_api("study journal: a row of the wrong number of variables",
                  _resume_journal(head + "\n" + json.dumps({"phase": "doe", "index": 0, "x": [1.0], "values": [1, 2],
                                                            "status": ""}) + "\n" + head + "\n"),
                  "evaluations.jsonl", "line 2")
    probe.add_api("study journal: a row of the wrong number of values",
                  _resume_journal(head + "\n" + json.dumps({"phase": "doe", "index": 0, "x": [1.0, 2.0],
                                                            "values": [1], "status": ""}) + "\n" + head + "\n"),
                  "evaluations.jsonl", "line 2")
    probe.add_api("study journal: a row whose status is not text",
                  _resume_journal(head + "\n" + json.dumps({"phase": "doe", "index": 0, "x": [1.0, 2.0],
                                                            "values": [1, 2], "status": 5}) + "\n" + head + "\n"),
                  "evaluations.jsonl", "line 2")
    probe.add_api("study journal: a header that is a JSON list", _resume_journal("[1, 2]\n"), "evaluations.jsonl",
                  "journal")

    # values of the wrong type, sign or range, each named with its file and field
    probe.add_cli("study: crank_axis with a letter", study, "s.toml", "crank_axis", "'x'",
                  files={"s.toml": edit(small, "crank_axis = [1, 0, 0]", 'crank_axis = ["x", 0, 0]')})
    probe.add_cli("study: crank_axis a string", study, "s.toml", "crank_axis", "'x'",
                  files={"s.toml": edit(small, "crank_axis = [1, 0, 0]", 'crank_axis = "x"')})
    probe.add_cli("study: crank_axis infinite", study, "s.toml", "crank_axis", "inf",
                  files={"s.toml": edit(small, "crank_axis = [1, 0, 0]", "crank_axis = [inf, 0, 0]")})
    probe.add_cli("study: crank_axis true", study, "s.toml", "crank_axis", "True",
                  files={"s.toml": edit(small, "crank_axis = [1, 0, 0]", "crank_axis = [true, 0, 0]")})
    probe.add_cli("study: hdm_rate frequency negative", study, "s.toml", "hdm_rate.frequency", "-17.4",
                  files={"s.toml": edit(small, '"17.4 Hz"', '"-17.4 Hz"')})
    probe.add_cli("study: hdm_rate amplitude zero", study, "s.toml", "hdm_rate.amplitude", "0 mm",
                  files={"s.toml": edit(small, '"0.1 mm"', '"0 mm"')})
    probe.add_cli("study: hdm_rate a number", study, "s.toml", "hdm_rate", "17.4",
                  files={"s.toml": edit(small, 'hdm_rate = { frequency = "17.4 Hz", amplitude = "0.1 mm" }',
                                        "hdm_rate = 17.4")})
    probe.add_cli("study: excitation line negative", study, "s.toml", "excitations.idle.line", "-30",
                  files={"s.toml": small + '\n[excitations]\nidle = { line = "-30 Hz" }\n'})
    probe.add_cli("study: excitations not a table", study, "s.toml", "excitations",
                  files={"s.toml": edit(small, 'evaluator = "rigid"', 'evaluator = "rigid"\nexcitations = 5')})
    probe.add_cli("study: scene a number", study, "s.toml", "scene", "5",
                  files={"s.toml": edit(small, 'scene = "{root}/scenes/powertrain_idle.xml"', "scene = 5")})
    probe.add_cli("study: objectives a table, not a list of tables", study, "s.toml", "objectives",
                  files={"s.toml": edit(edit(small, '[[objectives]]\nquantity = "coupling_sum"\n', ''),
                                        'evaluator = "rigid"',
                                        'evaluator = "rigid"\nobjectives = { quantity = "coupling_sum" }')})
    probe.add_cli("study: body a number", study, "s.toml", "body", "5",
                  files={"s.toml": edit(small, 'evaluator = "rigid"', 'evaluator = "rigid"\nbody = 5')})
    probe.add_cli("study: tolerance a bool", study, "s.toml", "tolerance", "True",
                  files={"s.toml": edit(small, 'tolerance = "10 %"', "tolerance = true")})
    probe.add_cli("study: name a list", study, "s.toml", "name",
                  files={"s.toml": edit(small, 'name = "small"', 'name = ["small"]')})

    probe.add_cli("study: optimize.tol negative", study, "s.toml", "optimize.tol", "-1e-06",
                  files={"s.toml": small + '\n[optimize]\ntol = -1e-6\n'})
    probe.add_cli("study: force_window key misspelt", study, "s.toml", "setle", "settle",
                  files={"s.toml": edit(small, 'evaluator = "rigid"',
                                        'evaluator = "rigid"\nforce_window = { setle = "1 s" }')})
    # unknown keys: named, with the closest known names
    probe.add_cli("study: top-level key misspelt", study, "s.toml", "evalutor", "evaluator",
                  files={"s.toml": edit(small, 'evaluator = "rigid"', 'evalutor = "rigid"')})
    probe.add_cli("study: [doe] key misspelt", study, "s.toml", "level", "levels",
                  files={"s.toml": edit(small, "levels = 3", "level = 3")})
    probe.add_cli("study: variable key misspelt", study, "s.toml", "toleranse", "tolerance",
                  files={"s.toml": edit(small, 'tolerance = "10 %"', 'toleranse = "10 %"')})
    probe.add_cli("study: constraint key misspelt", study, "s.toml", "maximum", "max",
                  files={"s.toml": edit(small, 'max = "40 Hz"', 'maximum = "40 Hz"')})

    # a byte-order mark (Windows editors write one): read as the mount files are
    probe.add_cli("study: UTF-8 byte-order mark", study, expect=probe.ACCEPT,
                  files={"s.toml": b"\xef\xbb\xbf" + small.replace("{root}", str(probe.ROOT)).encode()})
    probe.add_cli("study: a Latin-1 study file", study, "s.toml", "UTF-8",
                  files={"s.toml": ("# r\xe9glage\n" + small.replace("{root}", str(probe.ROOT))).encode("latin-1")})

    # a design of experiments too large, refused before anything runs (no journal left)
    probe.add_cli("study: full factorial too large", study, "s.toml", "doe.levels", "1000",
                  files={"s.toml": edit(small, "levels = 3", "levels = 1000")})
    probe.add_cli("study: latin hypercube of a billion samples", study, "s.toml", "doe.samples", "1000000000",
                  files={"s.toml": edit(small, 'method = "full_factorial"\nlevels = 3',
                                        'method = "latin_hypercube"\nsamples = 1000000000')})
