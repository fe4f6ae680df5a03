#!/usr/bin/env bash
# Regenerates the mesh fixtures in this folder with the real exporters (Debian 12 packages):
# OpenSCAD 2021.01 (`apt-get install openscad`) and FreeCAD 0.20 (`apt-get install freecad-python3`).
# Output order changes between OpenSCAD runs, so compare geometry, not bytes.
set -euo pipefail
cd "$(dirname "$0")"
scad() { openscad --export-format "$3" -o "$2" "$1" 2> "${2}.log" || { cat "${2}.log" >&2; exit 1; }; rm -f "${2}.log"; }
scad bracket.scad bracket_ascii.stl asciistl
scad bracket.scad bracket_bin.stl binstl
scad bracket.scad bracket.off off
scad bracket.scad bracket.3mf 3mf
scad bracket.scad bracket.amf amf
scad holdout_bracket.scad holdout_bracket.off off
scad polyhedron_inside_out.scad polyhedron_inside_out.stl asciistl
scad polyhedron_mixed.scad polyhedron_mixed.off off
scad shells.scad shells.off off
scad open_box.scad open_box.stl asciistl
scad nonmanifold.scad nonmanifold.stl asciistl
scad rounded.scad rounded_ascii.stl asciistl
scad rounded.scad rounded_bin.stl binstl
scad strap.scad strap_bin.stl binstl
# freecadcmd exits 0 even when the script raised: check the outputs exist.
rm -f freecad_part*.stl freecad_part.obj freecad_part.ply freecad_part.off freecad_part.txt
FFD_OUT="$PWD" freecadcmd freecad_part.py > /dev/null 2>&1 || true
for f in freecad_part_bin.stl freecad_part_ascii.stl freecad_part.obj freecad_part.ply freecad_part.off freecad_part.txt; do
  [ -s "$f" ] || { echo "regenerate: FreeCAD did not write $f" >&2; exit 1; }
done
ls -l
