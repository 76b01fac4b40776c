"""A geometry of another layout than the bundled one, identified once through ``hdm-mj fe``: a
spring-only part (no decoupler, no diaphragm: the lower chamber copied) over a 4 mm stroke, on the
coarsest mesh that carries the behaviour (66 quads, a few seconds of FE).

- issue 24 item 5(b): a stroke under 6 mm failed after all analyses, the rig check running the
  static test at its fixed 3 mm amplitude ("lower the amplitude or preload", an option ``fe`` does
  not have); the rig check's measure now follows the identified range;
- item 5(a): the chamber touches nothing while fluid is added, so the identified file has no
  contact stage (no ``stiffness_added_contact`` or ``contact_volume``) and the mount model reads it;
- the cross-check fe -> static: the identified file through the rig's static test
  (``hdm-mj static FILE --amp STROKE/2``) reproduces the FE's filled force-deflection curve within
  0.5 % at every FE deflection (0.08 % measured). The two are independent: the rig integrates the
  graph model of the mount in time from the identified laws; the FE curve is the FE solid with the
  fluid at rest.
"""

import re
import tomllib

import numpy as np
import pytest

from .helpers import needs_fe, read_csv as _csv, run_cli as _cli, static_deviation_from_fe

pytestmark = needs_fe

GEOMETRY = '''
name = "spring_only"
unit = "mm"
[materials.spring]
model = "mooney_rivlin"
C10 = "0.409016 MPa"
C01 = "-0.019916 MPa"
[parts.spring]
role = "spring"
material = "spring"
mesh_size = "5 mm"
outline = [[0, 11.5, "wetted"], [16, 11.5, "wetted"], [42, 4, "fixed"], [42, 24, "free"],
           [20.25, 44, "core"], [20.25, 22, "core"], [0, 22, "axis"]]
[contacts.track_top]
z = "0 mm"
facing = "up"
parts = ["spring"]
[analysis]
stroke = "4 mm"
step = "0.5 mm"
preloads = ["0 N", "300 N"]
upper_volume_added = "4000 mm^3"
upper_volume_removed = "2000 mm^3"
volume_increments = 3
[lower_chamber]
volumetric_stiffness = "0.1 Pa/mm^3"
[track]
length = "180 mm"
area = "40 mm^2"
wetted_perimeter = "26 mm"
roughness = "0.01 mm"
chamber_area = "2500 mm^2"
bend_angle = "300 deg"
bend_radius = "30 mm"
[fluid]
name = "glycol-water"
density = "1070 kg/m^3"
kinematic_viscosity = "3.5 mm^2/s"
'''




@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("spring_only")
    geo = root / "spring_only.toml"
    geo.write_text(GEOMETRY)
    out = root / "out"
    rc, stdout, stderr = _cli("fe", str(geo), "--out", str(out), "--no-figures")
    assert rc == 0, stderr
    return out, stdout


def test_a_stroke_under_6_mm_is_identified_and_checked_over_its_own_range(run):
    out, stdout = run
    assert "static stiffness, filled, 0-4 mm" in stdout and "piston area A_p at 0 / 4 mm" in stdout
    assert re.search(r"rig check: the identified file in the static test over 0-4 mm differs", stdout)
    assert "next: hdm-mj static" in stdout and stdout.rstrip().endswith("--amp 2")
    assert _csv(out / "rig_check.csv")["deviation_pct"].max() < 0.5


def test_a_chamber_touching_nothing_gives_a_file_without_contact_stage(run):
    out, stdout = run
    up = tomllib.loads((out / "mount.toml").read_text())["upper_chamber"]
    assert set(up) == {"preload", "stiffness_added", "stiffness_removed"}
    added = np.array(up["stiffness_added"]["values"])
    assert np.all((added > 50) & (added < 150))  # Pa/mm^3, the spring's walls alone (docs/fe.md: about 71)
    assert "no contact stage" in stdout
    assert "FLAG: 'spring' starts touching nothing" in (out / "mount.toml").read_text()


def test_identified_file_through_hdm_mj_static_reproduces_the_fe_mount_curve(run, tmp_path):
    out = run[0]
    assert _csv(out / "mount_static.csv")["deflection_mm"][-1] == pytest.approx(4.0)
    assert static_deviation_from_fe(out, tmp_path) < 0.005
