#!/bin/sh
# demo.sh - `make demo`, the main job: build the project's maps into .qt
# files and render them, with the robot's placement, into out/.
set -e
PATH="$NAVBOT_BIN:$PATH"
mkdir -p out
for m in vansco loop office; do
    mapedit build maps/$m.map -o out/$m.qt
    mapedit render maps/$m.map -o out/$m.png --grid --robot maps/robot.map
    echo "demo: out/$m.qt and out/$m.png"
done
mapedit info out/vansco.qt | sed 's/^/demo: /' | head -12
