#!/bin/sh
# botsim_video.sh - botsim --video: a run as .mp4 and .webm, read back with
# ffprobe (package ffmpeg): the codec the name asks for, the size, and the
# frame count (packets, one a frame, counted by demuxing: the H.264
# decoder's count leaves out the first B-frame delay) and duration the
# run's length and --video-rate give (a frame
# every 1000 * RATE / 25 simulated ms from the first millisecond, 25 a
# second of video); with --3d the 3D view beside the 2D one; bad options
# refused before the run; a run killed part way leaves no video and no
# temporary.
set -u
T=${NAVBOT_TMP:-$(mktemp -d)}
fail() { echo "botsim_video: FAIL: $*"; exit 1; }
command -v ffprobe >/dev/null 2>&1 || fail "ffprobe missing (make deps installs ffmpeg)"

probe() { # FILE: codec width height frames duration
    ffprobe -v error -count_packets -select_streams v:0 -show_entries stream=codec_name,width,height,nb_read_packets \
        -show_entries format=duration -of default=nw=1:nk=1 "$1" | tr '\n' ' '
}
# expect FILE REPORT RATE CODEC WIDTH HEIGHT
expect() {
    set -- "$1" "$2" "$3" "$4" "$5" "$6" $(probe "$1")
    ticks=$(sed -n 's/^  "ticks": \([0-9]*\),/\1/p' "$2")
    want=$(awk -v t="$ticks" -v r="$3" 'BEGIN { e = int(r * 1000 / 25 + 0.5); print int((t - 1) / e) + 1 }')
    [ "$7" = "$4" ] || fail "$1: codec $7, not $4"
    [ "$8" = "$5" ] && [ "$9" = "$6" ] || fail "$1: $8 x $9, not $5 x $6"
    [ "${10}" = "$want" ] || fail "$1: ${10} frames, not $want (ticks $ticks, rate $3)"
    awk -v d="${11}" -v n="$want" 'BEGIN { exit !(d >= n / 25 - 0.05 && d <= n / 25 + 0.05) }' ||
        fail "$1: lasts ${11} s, not $want / 25"
    echo "botsim_video: $1: $7 $8 x $9, $want frames, ${11} s"
}

botsim maps/loop.map --quiet --video $T/run.mp4 --video-rate 20 --report $T/r1.json || fail "the mp4 run"
expect $T/run.mp4 $T/r1.json 20 h264 558 398
botsim maps/loop.map --quiet --until 60 --video $T/run.webm --3d --video-rate 8 --video-size 640x240 --report $T/r2.json ||
    fail "the webm run"
expect $T/run.webm $T/r2.json 8 vp9 640 240

# refusals, before anything runs
for bad in "--video $T/x.avi" "--video-rate 5" "--video $T/x.mp4 --video-size 641x240" "--video $T/x.mp4 --video-size 10x10" \
           "--video $T/x.mp4 --video-rate 0"; do
    botsim maps/loop.map --quiet $bad 2>$T/e.txt
    [ $? -eq 2 ] || fail "'$bad' is not a usage error: $(cat $T/e.txt)"
done
[ ! -e $T/x.mp4 ] && [ ! -e $T/x.avi ] || fail "a refused run left a video"

# killed part way: nothing left behind
botsim maps/loop.map --quiet --realtime 50 --video $T/killed.mp4 &
pid=$!
sleep 2
kill -TERM $pid
wait $pid
[ ! -e $T/killed.mp4 ] || fail "a killed run left its video"
ls -a $T | grep -q 'killed' && fail "a killed run left a temporary: $(ls -a $T)"
echo "botsim_video: refusals before the run, nothing left by a killed run"
