"""The FE identification command: ``hdm-mj fe GEOMETRY --out DIR``."""

from __future__ import annotations

import sys

from ..units import in_unit
from .arguments import finite_float
from .common import add_command, finish_output, output_folder, typed

__all__ = ["register"]


def register(sub) -> None:
    f = add_command(sub, "fe", help="FE identification of a mount's rubber parts (paper section 4; needs the [fe] extra)",
                    description="Mesh the geometry's cross-section, run the FE analyses (spring static curve and "
                                "A_p, filled mount, upper chamber at each preload, lower chamber) and write the "
                                "identified mount parameter file DIR/mount.toml with CSVs and figures.")
    f.add_argument("geometry", help="a geometry TOML path, or a bundled geometry name (schematic_hdm)")
    f.add_argument("--out", help="folder for mount.toml, the CSVs and the figures")
    f.add_argument("--mesh-factor", type=typed(finite_float, "--mesh-factor", minimum=0.0), default=1.0,
                   help="multiply every part's mesh_size (default 1)")
    f.add_argument("--convergence", action="store_true",
                   help="also run the mesh-convergence study of the static stiffness and A_p")
    f.add_argument("--no-rig-check", action="store_true",
                   help="skip the static test of the identified file against the FE curve")
    f.add_argument("--no-figures", action="store_true", help="write no figures")
    f.set_defaults(func=run_fe)


def run_fe(args) -> int:
    from ..fe import load_geometry, require_fe
    from ..fe.pipeline import stages, static_amplitude
    from ..fe.report import format_summary
    from ..workflows.fe import run_fe as fe_job

    require_fe()
    geometry = load_geometry(args.geometry)
    out = output_folder(args)
    names = stages(geometry, with_rig_check=not args.no_rig_check)
    print(f"{geometry.name}: {len(names)} analyses ({', '.join(names)})", file=sys.stderr, flush=True)
    done = []

    def progress(name: str, seconds: float) -> None:
        if name in names:
            done.append(name)
            name = f"[{len(done)}/{len(names)}] {name}"
        print(f"  {name}: {seconds:.1f} s", file=sys.stderr, flush=True)

    run = fe_job(geometry, out=out, progress=progress, size_factor=args.mesh_factor, figures=not args.no_figures,
                 rig_check=not args.no_rig_check, convergence=args.convergence)
    print(format_summary(run.identification))
    if run.convergence is not None:
        s = run.convergence
        print("  mesh convergence: " + ", ".join(
            f"{c} cells {in_unit(k, 'N/mm'):.2f} N/mm, A_p {in_unit(a, 'mm^2'):.0f} mm^2"
            for c, k, a in zip(s.cells, s.stiffness, s.piston_area)))
        print(f"    change between the two finest: stiffness {in_unit(s.change('stiffness'), '%'):.2f} %, "
              f"A_p {in_unit(s.change('piston_area'), '%'):.2f} %")
        for what, label, unit in (("stiffness", "stiffness", "N/mm"), ("piston_area", "A_p", "mm^2")):
            ex = s.extrapolation(what)
            if ex is None:
                settled = s.change(what) < 1e-4  # a change at the solver's tolerance has no order to estimate
                print(f"    {label}: " + ("settled to 0.01 % between the finest meshes" if settled else
                                          "the three finest meshes do not converge monotonically (no Richardson estimate)"))
            else:
                own = ex.error.get(args.mesh_factor)
                print(f"    {label}: Richardson limit {in_unit(ex.limit, unit):.5g} {unit} (observed order {ex.order:.2f})"
                      + ("" if own is None else f"; the identification's mesh is {in_unit(own, '%'):+.2f} % from it"))
    print(f"  total {run.wall_s:.1f} s")
    finish_output(out, run.files.values())
    if out is not None:
        amp = static_amplitude(float(run.identification.mount.deflection[-1]))  # inside the identified range
        print(f"  next: hdm-mj static {out.path / 'mount.toml'} --amp {in_unit(amp, 'mm'):g}")
    return 0
