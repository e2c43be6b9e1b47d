# Edgar Experimental Mine (see ../../../shared/data/worlds/MANIFEST.md). The file is Y up although
# its COLLADA header says Z; a stray 2 m cube at the origin is dropped. The tunnels have floors and
# walls but no ceiling: the bounds' top layer (z 5.4-5.6, just under the 5.62 m wall tops)
# closes them, and the other faces sit just outside the mine (open portals closed). 110 M cells.
name: edgar_mine
source: ../../../shared/data/worlds/edgar_mine.dae
up_axis: y
drop_meshes: [Cube-mesh]
bounds: {min: [-0.6, -506.8, -0.4], max: [287.4, 0.6, 5.6]}
start: [103.9, -330.0, 2.5]   # in the long north-south drift, ≥ 1.4 m clearance
start_yaw: 1.5708
# The shell has holes: scans through them made frontier regions outside the mine (one of
# 1,236 m³ over 3 m from any reachable cell), and topo chased them (15.4 % at 900 s; 22.4 %
# sealed). What the vehicle cannot reach is made solid.
seal_unreachable: true
