"""Probe cases of the scene parts (issue 24, items 9 and 10): mounts whose base site is on the
mounted body, gaps between a mount's sites, forces on any body, plugin errors through the
documented compile function, the recording reader. Loaded by tools/probe_bad_inputs.py."""


def register(probe) -> None:
    edit, Q = probe.edit, probe.QUARTER
    scene = probe.add_scene
    scene("scene: refsite equal to the actuator's own site", edit(Q, 'value="mount_base"', 'value="mount_top"'),
          "mount_top", "own site")
    scene("scene: refsite on the mounted body", edit(edit(Q, 'value="mount_base"', 'value="pt_site"'),
                                                     '<site name="mount_top" pos="0 0 -0.1"/>',
                                                     '<site name="mount_top" pos="0 0 -0.1"/><site name="pt_site"/>'),
          "pt_site", "both on body 'powertrain'")
    scene("scene: a gap between the mount's sites", edit(Q, '<site name="mount_top" pos="0 0 -0.1"/>',
                                                         '<site name="mount_top" pos="0 0 -0.09"/>'),
          "mount", "10.000 mm", "coincide at the design pose")
    scene("scene: a force on a site", edit(Q, 'instance="engine" joint="pt_z"',
                                           'instance="engine" site="mount_top" gear="0 0 1 0 0 0"'),
          expect=probe.ACCEPT)
    scene("scene: a force gear mixing force and torque", edit(Q, 'instance="engine" joint="pt_z"',
                                                              'instance="engine" site="mount_top" gear="0 0 1 0 0 1"'),
          "engine", "both force and torque")
    scene("scene: a torque gear with an amplitude in N", edit(Q, 'instance="engine" joint="pt_z"',
                                                              'instance="engine" site="mount_top" gear="0 0 0 0 0 1"'),
          "amplitude", "50 N")
    scene("scene: a force on a gear of zeros", edit(Q, 'instance="engine" joint="pt_z"',
                                                    'instance="engine" site="mount_top" gear="0 0 0 0 0 0"'),
          "engine", "no component")

    def compile_model(xml):
        def call(tmp):
            from hdm_mj.mj import compile_model as compile_

            (tmp / "lumped_notes.toml").write_text(probe.LUMPED, encoding="utf-8")
            (tmp / "s.xml").write_text(xml, encoding="utf-8")
            return compile_(tmp / "s.xml")
        return call

    probe.add_api("compile_model: refsite equal to the actuator's own site",
                  compile_model(edit(Q, 'value="mount_base"', 'value="mount_top"')), "s.xml", "own site")
    probe.add_api("compile_model: a gap between the mount's sites",
                  compile_model(edit(Q, '<site name="mount_top" pos="0 0 -0.1"/>', '<site name="mount_top" pos="0 0 -0.09"/>')),
                  "s.xml", "10.000 mm")

    def read(name):
        return lambda tmp: __import__("hdm_mj.record.rerun", fromlist=["x"]).read_recording(tmp / name)

    probe.add_api("read_recording: no such file", read("nope.rrd"), "nope.rrd", "no such file")
    probe.add_api("read_recording: a text file", read("run.rrd"), "run.rrd", "not a rerun recording",
                  files={"run.rrd": "not a recording\n"})
    probe.add_api("read_recording: a folder", lambda tmp: __import__("hdm_mj.record.rerun", fromlist=["x"]).read_recording(tmp),
                  "no such file")
