# Room-and-pillar mine (see ../../../shared/data/worlds/MANIFEST.md), Z up although the header
# says Y. Rooms have floors and walls, no ceiling: the bounds' top layer (z 2.8-3.0, under the
# 2.75 m wall tops' thickened band) is the roof, the bottom layer closes the pillars. 31 M cells.
name: pittsburgh_mine
source: ../../../shared/data/worlds/pittsburgh_mine.dae
up_axis: z
bounds: {min: [-0.6, -327.8, -0.2], max: [252.9, 0.6, 3.0]}
# The start has 1.15 m clearance in a passage 2-3 m wide. The one before (98.5, -135.9, 1.7)
# was in a 1.4 m slot the planners' clearance does not fit through: every planner stopped there
# within 18 s at under 1 % coverage.
start: [199.0, -291.5, 1.6]
start_yaw: 1.5708
