"""Probe cases of the modal analysis and its crank axis (issue 24): the ``--crank-axis`` option of
``modes`` and ``simulate`` and the scene's ``<numeric name="hdm_mj.crank_axis">``."""

QUARTER_SCENE = "{root}/tests/data/quarter_lumped.xml"


def register(probe):
    add_cli, add_scene, edit = probe.add_cli, probe.add_scene, probe.edit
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
