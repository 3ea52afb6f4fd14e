# Paper A's object database (Sec. III-A, Fig. 5): 7 toy-block object models built from 12 surface
# models, plus the virtual plane surfaces #13, #14 that the cylindrical surfaces #10, #11 are
# sometimes detected as, and the two virtual object models composed of them.
#
# Perception reads this file (surface sizes, P(O_m, S_m)); the simulation builds its blocks from the
# same file (clutterbt.backends.objectdb.mesh), so the two cannot drift apart. The loader checks every
# face of every solid against the surface model it names (shape, and both size parameters within
# 0.5 mm): change a solid's dimensions and the surface sizes must follow.
#
# Units: millimetres here; the loader's meshes and frames are in metres.
#
# Surface models: shape is the generic shape of Sec. III-B, size_mm its two size parameters, the
# values perception gets from the minimum bounding shape and compares within 10 mm (Eq. 2):
#   rectangle  [long edge, short edge]                      (sorted, long >= short)
#   triangle   [base, height]: base = the longest side, height = the altitude onto it
#              (a right triangle with legs 60, 30 is [67.08, 26.83]); area = base * height / 2
#   circle     [diameter, diameter]                         (both the same; Eq. 1 squares M)
#   cylinder   [diameter, length along the axis]            (the curved surface of a full cylinder)
# Virtual surfaces (virtual: true, stands_for: the cylindrical surface) model one of the two planes
# a cylinder's visible half is seen as: each spans 90 degrees of arc, so it is a rectangle
# [length, chord] with chord = diameter / sqrt(2) (sorted as a rectangle).
#
# Object models: solid gives the geometry, faces the surface model of each face in the solid's face
# order (the loader checks the count):
#   box       size_mm [x, y, z], centred at the origin.      faces: +x, -x, +y, -y, +z, -z
#   prism     profile_mm: a counter-clockwise triangle in the x-y plane, extruded along z by length_mm;
#             centred at its centroid (the centre of mass).  faces: +z cap, -z cap, then side i
#             from profile vertex i to vertex i+1 (i = 0, 1, 2)
#   cylinder  diameter_mm, length_mm, axis z, centred; meshed with `segments` facets (default 32).
#             faces: +z circle, -z circle, curved side
# Two faces are adjacent when they share an edge of the solid (box: every pair but opposite faces;
# prism: each cap with every side, the sides with each other; cylinder: each circle with the side).
# Virtual object models (virtual: true, stands_for: the real object) are the real object with its
# cylindrical face replaced by the two virtual planes; they share its solid, colours and adjacency
# (the two planes adjacent to each other and to whatever the cylindrical face touched).
#
# colours: RGB in [0, 1], well-separated hues for HSV clustering (hue 0, 51, 132, 223, 281 degrees);
# each object lists the colours it may come in (yellow for all, as in the paper's Fig. 6).

format: 1
density_kg_m3: 700.0 # painted beech toy blocks

colours:
  red: [0.86, 0.10, 0.10]
  yellow: [0.95, 0.82, 0.08]
  green: [0.12, 0.62, 0.22]
  blue: [0.10, 0.32, 0.86]
  purple: [0.58, 0.16, 0.78]

surfaces:
  - {id: 1, shape: rectangle, size_mm: [50.0, 50.0], note: "cube face"}
  - {id: 2, shape: rectangle, size_mm: [30.0, 30.0], note: "bar end, wedge back"}
  - {id: 3, shape: rectangle, size_mm: [60.0, 30.0], note: "bar side, plank face, wedge and roof bottom"}
  - {id: 4, shape: rectangle, size_mm: [60.0, 20.0], note: "plank long edge"}
  - {id: 5, shape: rectangle, size_mm: [30.0, 20.0], note: "plank short edge"}
  - {id: 6, shape: triangle, size_mm: [60.0, 30.0], note: "roof end (isosceles right triangle)"}
  - {id: 7, shape: rectangle, size_mm: [42.43, 30.0], note: "roof slope"}
  - {id: 8, shape: triangle, size_mm: [67.08, 26.83], note: "wedge end (right triangle, legs 60 and 30)"}
  - {id: 9, shape: rectangle, size_mm: [67.08, 30.0], note: "wedge slope"}
  - {id: 10, shape: cylinder, size_mm: [30.0, 60.0], note: "column side"}
  - {id: 11, shape: cylinder, size_mm: [30.0, 30.0], note: "drum side"}
  - {id: 12, shape: circle, size_mm: [30.0, 30.0], note: "column and drum end"}
  - {id: 13, shape: rectangle, size_mm: [60.0, 21.21], virtual: true, stands_for: 10, note: "column side seen as one of two planes"}
  - {id: 14, shape: rectangle, size_mm: [30.0, 21.21], virtual: true, stands_for: 11, note: "drum side seen as one of two planes"}

objects:
  - id: 1
    name: cube
    solid: {kind: box, size_mm: [50.0, 50.0, 50.0]}
    faces: [1, 1, 1, 1, 1, 1]
    colours: [red, yellow, blue]
  - id: 2
    name: square_bar
    solid: {kind: box, size_mm: [60.0, 30.0, 30.0]}
    faces: [2, 2, 3, 3, 3, 3]
    colours: [red, yellow, green, blue]
  - id: 3
    name: wedge
    solid: {kind: prism, profile_mm: [[0.0, 0.0], [60.0, 0.0], [0.0, 30.0]], length_mm: 30.0}
    faces: [8, 8, 3, 9, 2]
    colours: [yellow, green, purple]
  - id: 4
    name: plank
    solid: {kind: box, size_mm: [30.0, 60.0, 20.0]}
    faces: [4, 4, 5, 5, 3, 3]
    colours: [red, yellow, blue, purple]
  - id: 5
    name: roof
    solid: {kind: prism, profile_mm: [[-30.0, 0.0], [30.0, 0.0], [0.0, 30.0]], length_mm: 30.0}
    faces: [6, 6, 3, 7, 7]
    colours: [red, yellow, green]
  - id: 6
    name: column
    solid: {kind: cylinder, diameter_mm: 30.0, length_mm: 60.0, segments: 32}
    faces: [12, 12, 10]
    colours: [yellow, green, blue]
  - id: 7
    name: drum
    solid: {kind: cylinder, diameter_mm: 30.0, length_mm: 30.0, segments: 32}
    faces: [12, 12, 11]
    colours: [red, yellow, purple]
  - id: 8
    name: column_seen_as_planes
    virtual: true
    stands_for: 6
    faces: [12, 12, 13, 13]
  - id: 9
    name: drum_seen_as_planes
    virtual: true
    stands_for: 7
    faces: [12, 12, 14, 14]
