# Paper B's table-world object classes (the SSD detector's four: apple, banana, cup, bottle).
#
# Meshes are made by make_table_meshes.py (deterministic; rerun it after changing a shape and update
# size_m here: the tests compare the two). Paths are relative to this file.
#
# Frame of every mesh: metres, z up, origin at the centre of the bottom of the bounding box, so the
# object stands on z = 0 in its resting pose (the banana lies on its side, curving in the x-y plane,
# long along x).
#
# Per class:
#   mesh           visual mesh (closed, outward-oriented triangles)
#   mass_kg        mass
#   colour         RGB in [0, 1] (the class's usual colour; a scene may vary it)
#   size_m         bounding-box extents [x, y, z] of the mesh (the real-world size)
#   grasp_width_m  the gripper opening the object needs across its grasp (the width between the
#                  fingers' contact points), at grasp_height_m above the bottom
#   collision      how to build the collision shape:
#                    convex_hull  the visual mesh's convex hull (pybullet's default for a GEOM_MESH)
#                    compound     the union of the listed convex pieces (each a closed convex OBJ in
#                                 the same frame); the cup's pieces leave its top open

format: 1

objects:
  apple:
    mesh: table/apple.obj
    mass_kg: 0.18
    colour: [0.78, 0.10, 0.10]
    size_m: [0.0750, 0.0750, 0.0615]
    grasp_width_m: 0.075
    grasp_height_m: 0.030
    collision: {kind: convex_hull}
  banana:
    mesh: table/banana.obj
    mass_kg: 0.12
    colour: [0.95, 0.85, 0.20]
    size_m: [0.1839, 0.0494, 0.0305]
    grasp_width_m: 0.036
    grasp_height_m: 0.015
    collision:
      kind: compound
      pieces: [table/banana_collision_00.obj, table/banana_collision_01.obj, table/banana_collision_02.obj, table/banana_collision_03.obj]
  cup:
    mesh: table/cup.obj
    mass_kg: 0.25
    colour: [0.92, 0.92, 0.90]
    size_m: [0.0800, 0.0800, 0.0950]
    grasp_width_m: 0.080
    grasp_height_m: 0.060
    collision:
      kind: compound
      pieces:
        - table/cup_collision_00.obj
        - table/cup_collision_01.obj
        - table/cup_collision_02.obj
        - table/cup_collision_03.obj
        - table/cup_collision_04.obj
        - table/cup_collision_05.obj
        - table/cup_collision_06.obj
        - table/cup_collision_07.obj
        - table/cup_collision_08.obj
        - table/cup_collision_09.obj
        - table/cup_collision_10.obj
        - table/cup_collision_11.obj
        - table/cup_collision_12.obj
        - table/cup_collision_13.obj
        - table/cup_collision_14.obj
        - table/cup_collision_15.obj
        - table/cup_collision_16.obj
  bottle:
    mesh: table/bottle.obj
    mass_kg: 0.50
    colour: [0.55, 0.75, 0.95]
    size_m: [0.0650, 0.0650, 0.2100]
    grasp_width_m: 0.065
    grasp_height_m: 0.090
    collision: {kind: convex_hull}
