"""``hdm-mj examples DIR``: the bundled scenes, MJCF parts, mounts, studies and data, copied to edit."""

from __future__ import annotations

from .common import add_command

__all__ = ["register"]


def register(sub) -> None:
    e = add_command(sub, "examples", help="copy the bundled scenes, MJCF parts, mounts, studies and example data "
                                          "into a folder to edit",
                    description="Copies scenes/ (with mounts/ and studies/), mjcf/ and examples/data/ into DIR in "
                                "the repository's layout, so the scenes' includes and relative mount paths and "
                                "the studies' scene paths keep working there.")
    e.add_argument("dir", metavar="DIR", help="the folder to create (or an empty one)")
    e.add_argument("--force", action="store_true", help="write into a folder that is not empty (files of the "
                                                        "same name are overwritten)")
    e.set_defaults(func=run)


def run(args) -> int:
    from ..resources import EXAMPLE_FOLDERS, copy_examples

    files = copy_examples(args.dir, force=args.force)
    print(f"{args.dir}: {len(files)} files ({', '.join(f + '/' for f in EXAMPLE_FOLDERS)})")
    print(f"  simulate a copied scene:  cd {args.dir} && hdm-mj simulate scenes/powertrain_idle.xml --duration 1 "
          f"--excitation idle --out run")
    print("  run the copied study:     hdm-mj study scenes/studies/decouple_6dof.toml --out study-out")
    print("  fit the example data:     hdm-mj fit examples/data/fit_measured_lumped.csv "
          "--mount examples/data/fit_start_lumped.toml --out fit-out "
          "--free rubber.stiffness,rubber.damping,upper_chamber.compliance,track.inertance,track.resistance,track.quadratic_resistance")
    return 0
