#!/usr/bin/env python3
"""Loads every scene of models/ and tests/scenes/ (recursively) in the installed `mujoco`
(PyPI; the planner itself links MuJoCo 2.2.2) and prints a markdown table: the file,
whether today's MuJoCo loads it, and its error if not. tests/scenes/refused/ holds scenes
our own loader refuses on purpose; they are listed too (MuJoCo itself should load them),
marked as such. Exits 1 if a file outside refused/ fails to load.

Usage: python3 scripts/check_scenes_today.py [REPO_ROOT]
"""
import pathlib
import sys

import mujoco

ROOT = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)


def scenes(root):
    """Every .xml under models/ and tests/scenes/, sorted, with whether it is a refused one."""
    out = []
    for top in ("models", "tests/scenes"):
        for path in sorted((root / top).rglob("*.xml")):
            rel = path.relative_to(root)
            out.append((rel, rel.parts[:3] == ("tests", "scenes", "refused")))
    return out


def load_error(path):
    """None if MuJoCo loads the file, else its error on one line."""
    try:
        mujoco.MjModel.from_xml_path(str(path))
        return None
    except Exception as e:  # mujoco raises ValueError for XML and compile errors
        return " ".join(str(e).split())


def main():
    print(f"MuJoCo {mujoco.__version__} (`mujoco` from PyPI)\n")
    print("| file | loads in today's mujoco | error |")
    print("|---|---|---|")
    bad = 0
    for rel, refused in scenes(ROOT):
        err = load_error(ROOT / rel)
        name = f"`{rel}`" + (" (refused by contact-rrt on purpose)" if refused else "")
        print(f"| {name} | {'yes' if err is None else 'no'} | {(err or '').replace('|', '/')} |")
        bad += err is not None and not refused
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
