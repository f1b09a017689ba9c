# office.inc - the materials and furniture of the hand-drawn floors in
# maps/floors (included by them; not a floor itself, so it is not named
# .map).  The first six surfaces are those of maps/cubicles.map, with the
# same values, so that a cubicle here is seen as one on the thesis floor;
# the others are what an office adds.
#
# Templates are drawn in their own frame; a room's contents face -y (the
# hallway) unless said otherwise.

surface drywall    ir=0.9  sonar=0.9  color=#5a5a5a height=260
surface partition  ir=0.7  sonar=0.45 color=#9c8f74 height=160
surface cabinet    ir=0.1  sonar=0.95 color=#151515 height=70
surface shelf      ir=0.85 sonar=0.8  color=#8b5a2b height=110
surface desk       ir=0.8  sonar=0.8  color=#b08850 height=75
surface chair      ir=0.5  sonar=0.5  color=#3050a0 height=90
# black-painted steel bookshelf: as dark to the IR as the filing cabinets
surface blackshelf ir=0.12 sonar=0.8  color=#262626 height=180
# a wooden door leaf, and the painted wooden casing of a framed doorway
surface door       ir=0.6  sonar=0.8  color=#a06a3a height=205
surface frame      ir=0.75 sonar=0.85 color=#d0c8b8 height=215
# a painted concrete column
surface concrete   ir=0.8  sonar=0.95 color=#8c8c8c height=260
# white melamine (a copier, a water cooler, a light cabinet)
surface white      ir=0.95 sonar=0.85 color=#d8d8d8 height=120

# A desk with its chair in front of it (towards -y).
define workstation {
  rect 0 0 150 75 surface=desk
  rect 52 -60 45 45 surface=chair
}

# A meeting table with four chairs.
define meeting {
  rect 0 0 180 90 surface=desk
  rect 20 -50 45 45 surface=chair
  rect 115 -50 45 45 surface=chair
  rect 20 95 45 45 surface=chair
  rect 115 95 45 45 surface=chair
}

# What an office of about 300 x 300 holds, its hallway wall along y = 0
# and its door at x 30..120: the leaf open against the room's left wall,
# a desk along the back, a black filing cabinet in the far right corner.
define office_kit {
  rect 30 12 4 85 surface=door
  use workstation at 130 205
  rect 235 150 50 45 surface=cabinet
}

# The same with the door at x 180..270 (leaf against the right wall).
define office_kit_r {
  rect 266 12 4 85 surface=door
  use workstation at 20 205
  rect 15 150 50 45 surface=cabinet
}

# A cubicle, a row and a block of them, as in maps/cubicles.map: 250 wide
# and 300 deep, the entrance facing -y, framed by a black filing cabinet
# flush with the face and a bookshelf 15 cm back, 2 cm joints between
# panels.
define cubicle {
  rect 0 0 5 149 surface=partition
  rect 0 151 5 149 surface=partition
  rect 7 0 55 45 surface=cabinet
  rect 152 15 95 30 surface=shelf
  rect 10 215 230 80 surface=desk
  rect 190 120 50 95 surface=desk
  rect 95 140 45 45 surface=chair
}

define cuberow {
  use cubicle at 0 0
  use cubicle at 250 0
  use cubicle at 500 0
  use cubicle at 750 0
  rect 1000 0 5 300 surface=partition
}

# 1005 x 605: two rows back to back, entrances on both long faces.
define cubeblock {
  use cuberow at 0 0
  use cuberow at 1005 605 rotate 180
  rect 0 300 1005 5 surface=partition
}

# A block of six offices, 912 x 612: three facing south (doors at x
# 30..120, 330..420, 630..720), three facing north (doors at x 192..282,
# 492..582, 792..882), a spine between.  Its hallway walls are the
# subgroup `shell`, drawn counter-clockwise round the block; give them
# their thickness after placing a copy: `depth COPY.shell 12 in`.
define officeblock {
  group shell {
    poly 120 0 330 0 surface=drywall
    poly 420 0 630 0 surface=drywall
    poly 720 0 912 0 912 612 882 612 surface=drywall
    poly 792 612 582 612 surface=drywall
    poly 492 612 282 612 surface=drywall
    poly 192 612 0 612 0 0 30 0 surface=drywall
  }
  rect 12 300 888 12 surface=drywall
  rect 294 12 12 288 surface=drywall
  rect 594 12 12 288 surface=drywall
  rect 306 312 12 288 surface=drywall
  rect 606 312 12 288 surface=drywall
  rect 30 12 4 85 surface=door
  rect 330 12 4 85 surface=door
  rect 630 12 4 85 surface=door
  rect 878 515 4 85 surface=door
  rect 578 515 4 85 surface=door
  rect 278 515 4 85 surface=door
  use workstation at 130 213
  use workstation at 430 213
  use workstation at 730 213
  use workstation at 892 399 rotate 180
  use workstation at 592 399 rotate 180
  use workstation at 292 399 rotate 180
  rect 235 120 50 45 surface=cabinet
  rect 535 120 50 45 surface=cabinet
  rect 835 120 50 45 surface=cabinet
  rect 622 430 50 45 surface=cabinet
  rect 322 430 50 45 surface=cabinet
  rect 22 430 50 45 surface=cabinet
}
