"""Bad-input probe cases of fitting and measured data (issue 24, items 4, 8 and 9): free keys and
bounds given as one string, the quality gate's options, lab exports and their column maps.

Loaded by ``tools/probe_bad_inputs.py`` (``register(probe)``); run them with
``python tools/probe_bad_inputs.py -k fit:`` or ``-k measured:``.
"""

LUMPED = "tests/data/lumped_notes.toml"
POINTS = "freq_Hz,amp_mm,preload_N,K_abs_N_per_mm,loss_angle_deg\n" + "".join(
    f"{f},1,800,{k},{a}\n" for f, k, a in ((2, 260, 5), (5, 280, 15), (10, 330, 40), (20, 300, 30), (50, 290, 10)))
LAB = ("Frequency [Hz];Displacement p-p (mm);Preload [kN];Kdyn;Phase [rad]\n"
       "10,0;2,0;0,8;330,0;0,76794487\n20,0;2,0;0,8;300,0;0,52359878\n")
LAB_MAP = ("separator=semicolon,decimal=comma,freq=Frequency [Hz],amp_pp=Displacement p-p (mm),preload=Preload [kN],"
           "K_abs=Kdyn[kN/m],loss_angle=Phase [rad]")


def _fit(**kw):
    def call(tmp):
        from hdm_mj.fit import fit_mount, read_stiffness_csv

        args = {"free": ["track.resistance"], "method": "linear"} | kw
        return fit_mount(read_stiffness_csv(tmp / "m.csv"), LUMPED, args.pop("free"), **args).values

    return call


def _read(columns, name="lab.csv"):
    def call(tmp):
        from hdm_mj.measured import read_stiffness_csv

        spec = columns.replace("{tmp}", str(tmp)) if isinstance(columns, str) else columns
        return read_stiffness_csv(tmp / name, columns=spec).K

    return call


def register(probe) -> None:
    add_api, add_cli, REFUSE, ACCEPT = probe.add_api, probe.add_cli, probe.REFUSE, probe.ACCEPT
    data = {"m.csv": POINTS}
    # item 9: a string where a list of keys is expected
    add_api("fit: fit_mount(free='track.resistance'), a string for a list", _fit(free="track.resistance"),
            "free", "track.resistance", "list", files=data)
    add_api("fit: fit_mount(bounds='KEY=LO:HI'), a string for a list",
            _fit(bounds="track.resistance=1e7:1e9"), "bounds", "track.resistance=1e7:1e9", files=data)
    add_api("fit: fit_mount(free=[3]), a number for a key", _fit(free=[3]), "free", "3", files=data)
    add_api("fit: fit_mount(free=None)", _fit(free=None), "free", "None", files=data)
    add_api("fit: fit_mount(noise=2), a percentage for a fraction", _fit(noise=2), "noise", "2", files=data)
    add_api("fit: fit_mount(starts=0)", _fit(starts=0), "starts", "0", files=data)
    add_api("fit: fit_mount(starts=2.5)", _fit(starts=2.5), "starts", "2.5", files=data)
    add_cli("fit: --free with an empty key", ["fit", "{tmp}/m.csv", "--mount", LUMPED, "--free",
                                              "track.resistance,,track.inertance", "--method", "linear", "--out",
                                              "{tmp}/o"], "--free", "empty", files=data)
    # item 4: the quality gate's option, and a fit held by its bounds
    for bad in ("0", "-1", "nan", "150"):
        add_cli(f"fit: --noise {bad}", ["fit", "{tmp}/m.csv", "--mount", LUMPED, "--free", "track.resistance",
                                        "--noise", bad, "--out", "{tmp}/o"], "--noise", bad, files=data)
    add_cli("fit: a fit that ends on its bounds exits 3", ["fit", "{tmp}/m.csv", "--mount", LUMPED, "--free",
                                                           "track.resistance", "--bounds", "track.resistance=9e7:1.1e8",
                                                           "--method", "linear", "--starts", "1", "--out", "{tmp}/o"],
            "track.resistance", "bound", files=data)
    # item 8: lab exports and their column maps
    lab = {"lab.csv": LAB}
    add_api("measured: a lab export through a column map", _read(LAB_MAP), expect=ACCEPT, files=lab)
    add_api("measured: a column map naming a header the file lacks", _read(LAB_MAP.replace("Kdyn[", "Kdin[")),
            "Kdin", "lab.csv", files=lab)
    add_api("measured: a column map with a unit of the wrong dimension", _read(LAB_MAP.replace("kN/m", "mm")),
            "K_abs", "mm", files=lab)
    add_api("measured: a column map without the unit of a bare header", _read(LAB_MAP.replace("Kdyn[kN/m]", "Kdyn")),
            "K_abs", "Kdyn", "unit", files=lab)
    add_api("measured: a column map with an unknown role", _read(LAB_MAP + ",stiffness=Kdyn[N/mm]"),
            "stiffness", "role", files=lab)
    add_api("measured: a column map with a role twice", _read(LAB_MAP + ",freq=Frequency [Hz]"), "freq", "twice",
            files=lab)
    add_api("measured: a column map with separator=colon", _read(LAB_MAP.replace("semicolon", "colon")),
            "separator", "colon", files=lab)
    add_api("measured: a column map given as a number", _read(5), "5", files=lab)
    add_api("measured: a constant preload of the wrong dimension",
            _read(LAB_MAP.replace("preload=Preload [kN]", "preload=0.8 mm")), "preload", "0.8 mm", files=lab)
    add_api("measured: a map file that is not TOML", _read("{tmp}/map.toml"), "map.toml",
            files={**lab, "map.toml": "freq = [\n"})
    add_cli("measured: sweep --measured of a lab export without --columns",
            ["sweep", LUMPED, "--freq", "5,15,30", "--amp", "1", "--method", "linear", "--measured", "{tmp}/lab.csv"],
            "lab.csv", "semicolon", "--columns", files=lab)
    add_cli("measured: sweep --measured --columns naming a missing header",
            ["sweep", LUMPED, "--freq", "5,15,30", "--amp", "1", "--method", "linear", "--measured", "{tmp}/lab.csv",
             "--columns", LAB_MAP.replace("Phase [rad]", "Angle[rad]")], "Angle", "lab.csv", files=lab)
    add_cli("measured: sweep --measured --columns of a lab export", ["sweep", LUMPED, "--freq", "5,15,30", "--amp",
                                                                     "1", "--method", "linear", "--measured",
                                                                     "{tmp}/lab.csv", "--columns", LAB_MAP],
            expect=ACCEPT, files=lab)
    add_cli("fit: --columns with time histories", ["fit", "{tmp}/a.csv", "{tmp}/b.csv", "--mount", LUMPED, "--free",
                                                   "track.resistance", "--columns", LAB_MAP, "--out", "{tmp}/o"],
            "--columns", "2 files", files={"a.csv": POINTS, "b.csv": POINTS})
    assert REFUSE  # every case above without expect= is one to refuse
