#!/bin/sh
# demo.sh - `make demo`, the main job, what a newcomer wants to see:
#   1. the thesis's test floor (maps/vansco.map) built into a quad tree
#      and drawn;
#   2. botsim runs the AI on it: the robot maps the four inner loops as
#      maps/vansco.commands asks, then navigates a few routes on the graph
#      it made (into a cubicle and out again, across the floor and back);
#   3. the report's summary on the terminal; the graph over the map (the
#      counterpart of the thesis's figure 5-2), a handful of 2D and 3D
#      frames, the report, the event log and the radio log in out/;
#   4. botmon decodes the radio log and rebuilds the robot's graph from
#      the packets alone, which must equal the graph botsim saw;
#   5. the run as a video (vansco.mp4, 2D and 3D side by side, 200
#      simulated seconds a second), and a screenshot of the live view
#      (vansco-view.png) taken by headless Chromium while botsim --serve
#      runs the same job (skipped, saying so, without chromium).
# Everything is deterministic (seed 1) but the screenshot; it takes about half a
# minute on the 2-core build machine, most of it the video and the screenshot.
set -eu
PATH="$NAVBOT_BIN:$PATH"
O=out
mkdir -p $O
rm -rf $O/frames
say() { echo "demo: $*"; }

mapedit build maps/vansco.map -o $O/vansco.qt
mapedit render maps/vansco.map -o $O/vansco-map.png --grid --robot maps/robot.map
say "the floor: $O/vansco.qt, $O/vansco-map.png"

# the operator's script: map the loops, then some routes ("near X Y" picks
# the decision node nearest that point of the robot's own frame, as one
# would off the monitor's picture)
cp maps/vansco.commands $O/demo.commands
cat >>$O/demo.commands <<'EOF'
# Routes on the graph just made.
goto near 1908 -7
goto near 921 -693
goto near -155 735
goto near 278 -8
EOF
say "mapping maps/vansco.map, then 4 routes (botsim, seed 1)"
botsim maps/vansco.map --seed 1 --commands $O/demo.commands --until 6000 \
    --truth maps/vansco.truth --report $O/vansco-report.json --graph $O/vansco.graph \
    --graph-png $O/vansco-graph.png --log $O/vansco-log.jsonl --radio-log $O/vansco.radio \
    --frames $O/frames --every 240000 --3d --video $O/vansco.mp4 --video-rate 200
say "graph figure: $O/vansco-graph.png; frames: $O/frames/ ($(ls $O/frames | wc -l) files); video: $O/vansco.mp4"

# the monitor's side: the same graph from the radio packets alone
botmon --quiet --stats --graph $O/botmon.graph $O/vansco.radio | sed 's/^/demo: botmon: /'
sed -n 's/^node \(.*\) truth=.*/\1/p' $O/vansco.graph | sort >$O/sim.tmp
sed -n 's/^node //p' $O/botmon.graph | sort >$O/mon.tmp
if cmp -s $O/sim.tmp $O/mon.tmp; then
    say "botmon rebuilt the robot's graph from the radio log: the same $(wc -l <$O/mon.tmp) nodes as botsim's"
else
    say "botmon's graph differs from botsim's:"
    diff $O/sim.tmp $O/mon.tmp | head -n 5
    rm -f $O/sim.tmp $O/mon.tmp
    exit 1
fi
rm -f $O/sim.tmp $O/mon.tmp
say "report: $O/vansco-report.json, log: $O/vansco-log.jsonl, radio: $O/vansco.radio"

# the live view: the same job served, a screenshot of the page part way
if command -v chromium >/dev/null 2>&1 && command -v chromedriver >/dev/null 2>&1; then
    botsim maps/vansco.map --seed 1 --commands $O/demo.commands --serve 0 --realtime 200 --quiet 2>$O/serve.err &
    pid=$!
    url=""
    i=0
    while [ -z "$url" ] && [ $i -lt 300 ]; do
        sleep 0.1
        url=$(sed -n 's/^botsim: view: //p' $O/serve.err)
        i=$((i + 1))
    done
    if [ -n "$url" ] && python3 tests/browser/view_check.py shot "$url" $O/vansco-view.png 6 >/dev/null; then
        say "the live view (botsim --serve, as a browser shows it): $O/vansco-view.png"
    else
        say "no screenshot of the live view: $(cat $O/serve.err)"
    fi
    kill $pid 2>/dev/null
    wait $pid 2>/dev/null || true
    rm -f $O/serve.err
else
    say "no screenshot of the live view: chromium or chromedriver missing (make deps installs them)"
fi
