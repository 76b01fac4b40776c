"""mkdocs hook: each API page (docs/api/NAME.md) documents exactly its package's ``__all__``.

The page's source holds its title and a line of context; at every build this hook appends the
mkdocstrings directive with ``members:`` set to the package's ``__all__`` (read from the source
with ``ast``, nothing imported), so a name added to or dropped from ``__all__`` is added to or
dropped from the reference without anyone editing a page. A package that exports lazily (a
module-level ``__getattr__``, as ``hdm_mj.rig`` does to keep ``import hdm_mj.rig`` cheap) has no
static trace of its names for griffe to follow, so each such name is documented from the submodule
its table of homes (a module-level dict literal naming, for each name, the submodule defining it)
points to: the heading then reads ``hdm_mj.rig.harmonic.sweep``. (Inspecting the package instead
does not work here: mkdocstrings loads the whole ``hdm_mj`` package once, statically, and reuses it.)
"""

from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

#: the folder holding the ``hdm_mj`` package that is documented: the one Python imports (this
#: checkout when it is first on the path), wherever the site's sources were copied
ROOT = Path(importlib.util.find_spec("hdm_mj").origin).parents[1]
PREFIX = "api/"


def package_of_page(src_uri: str) -> str | None:
    """``api/rig.md`` -> ``hdm_mj.rig``, ``api/hdm_mj.md`` -> ``hdm_mj`` (``api/index.md`` -> None)."""
    if not (src_uri.startswith(PREFIX) and src_uri.endswith(".md")) or src_uri == PREFIX + "index.md":
        return None
    stem = src_uri[len(PREFIX):-3]
    return "hdm_mj" if stem == "hdm_mj" else "hdm_mj." + stem


def module_source(module: str) -> Path:
    path = ROOT.joinpath(*module.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def public_names(module: str) -> tuple[list[str], dict[str, str]]:
    """The module's ``__all__`` (in order) and, for the names it exports lazily through a
    ``__getattr__``, the submodule that defines each (empty for a package that imports them)."""
    tree = ast.parse(module_source(module).read_text(encoding="utf-8"))
    names: list[str] | None = None
    lazy = False
    tables: list[dict] = []
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            names = list(ast.literal_eval(node.value))
        elif isinstance(node, ast.AugAssign) and getattr(node.target, "id", None) == "__all__":
            names = (names or []) + list(ast.literal_eval(node.value))
        elif isinstance(node, ast.FunctionDef) and node.name == "__getattr__":
            lazy = True
        elif isinstance(node, ast.Assign) and isinstance(node.value, ast.Dict):
            try:
                tables.append(ast.literal_eval(node.value))
            except ValueError:
                pass
    if names is None and module == "hdm_mj":
        names = []      # the top level may export nothing itself: its page then only says what it is
    if names is None:
        raise ValueError(f"{module_source(module)}: no literal __all__ to document")
    if not lazy:
        # a name that is also a submodule's (hdm_mj.cli's ``main``) is the submodule to griffe,
        # which the package page does not render: it is documented from that submodule
        folder = module_source(module).parent
        return names, {n: f"{module}.{n}" for n in names
                       if (folder / f"{n}.py").is_file() or (folder / n / "__init__.py").is_file()}
    defined = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    wanted = [n for n in names if n not in defined]
    for table in tables:
        if all(n in table for n in wanted):
            return names, {n: f"{module}.{table[n]}" for n in wanted}
    raise ValueError(f"{module_source(module)}: exports lazily, but no dict literal names the home of each of {wanted}")


def api_directive(module: str) -> str:
    names, homes = public_names(module)
    direct = [n for n in names if n not in homes]
    lines = [f"::: {module}", "    options:", "      show_root_heading: false"]
    lines += (["      members:"] + [f"        - {n}" for n in direct]) if direct else ["      members: false"]
    for n in names:
        if n in homes:
            lines += ["", f"::: {homes[n]}.{n}", "    options:", "      show_root_heading: true"]
    return "\n".join(lines)


def on_page_markdown(markdown: str, page, config, files) -> str:
    module = package_of_page(page.file.src_uri)
    if module is None:
        return markdown
    return markdown.rstrip() + "\n\n" + api_directive(module) + "\n"
