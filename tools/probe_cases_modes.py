"""Probe cases of the modal analysis and its crank axis (issue 24): the ``--crank-axis`` option of
``modes`` and ``simulate`` and the scene's ``<numeric name="hdm_mj.crank_axis">``."""

QUARTER_SCENE = "{root}/tests/data/quarter_lumped.xml"


def register(probe):
    add_cli, add_scene, add_api, edit = probe.add_cli, probe.add_scene, probe.add_api, probe.edit
    accept = probe.ACCEPT
    for text, label in (("0,0,0", "all zero"), ("nan,0,1", "nan"), ("1,0", "two numbers"), ("roll", "a word"),
                        ("1;0;0", "semicolons"), ("1,0,0,0", "four numbers"), ("inf,0,0", "inf")):
        add_cli(f"modes: --crank-axis {label}", ["modes", QUARTER_SCENE, "--crank-axis", text, "--no-progress"],
                "--crank-axis", text)
    add_cli("modes: --crank-axis y", ["modes", QUARTER_SCENE, "--crank-axis", "y", "--no-progress"], expect=accept)
    add_cli("modes: --crank-axis 0,1,0", ["modes", QUARTER_SCENE, "--crank-axis", "0,1,0", "--no-progress"],
            expect=accept)
    add_cli("simulate: --crank-axis all zero", ["simulate", QUARTER_SCENE, "--duration", "0.01", "--crank-axis",
                                                "0 0 0"], "--crank-axis", "0 0 0")
    for data, label in (("0 0", "two numbers"), ("0 0 0", "all zero"), ("1 0 0 1", "four numbers")):
        add_scene(f"scene: crank axis numeric {label}",
                  edit(probe.QUARTER, "<worldbody>", f'<custom><numeric name="hdm_mj.crank_axis" data="{data}"/></custom>'
                                                      "\n  <worldbody>"), "hdm_mj.crank_axis", data)
    add_scene("scene: crank axis numeric 0 1 0", edit(probe.QUARTER, "<worldbody>",
                                                      '<custom><numeric name="hdm_mj.crank_axis" data="0 1 0"/></custom>'
                                                      "\n  <worldbody>"), expect=accept, extra=("--excitation", "shake"))
    for value, label in (((0, 0, 0), "all zero"), ("roll", "a word"), ((1.0, float("nan"), 0.0), "nan"), ((1, 0), "two")):
        add_api(f"modal_analysis(crank_axis={label})", probe._scene(lambda s, v=value: _modes(s, crank_axis=v)),
                "crank_axis", repr(value) if not isinstance(value, tuple) else str(value[0]))
    add_api("modal_analysis(crank_axis='y')", probe._scene(lambda s: _modes(s, crank_axis="y")), expect=probe.ACCEPT)
    add_api("modal_analysis with a scene's crank axis set to zero", probe._scene(lambda s: _modes(s, set_axis=(0, 0, 0))),
            "crank_axis", "(0, 0, 0)")


def _modes(scene, *, crank_axis=None, set_axis=None):
    from hdm_mj.pms import modal_analysis

    if set_axis is not None:
        scene.crank_axis = set_axis
    return modal_analysis(scene, crank_axis=crank_axis)
