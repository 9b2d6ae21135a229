# The replication (2026-12-24): repetition 1 of the 14 objects outside YCB, Act-VH and both randoms,
# IGR and the hull; everything else as config/studies/final_retry.yaml.
custom_objects: {cone: data/cone.stl, capsule: data/capsule.stl, bracket: data/bracket.stl,
                 annulus: data/annulus.stl}
test_objects: [own_cup, own_tube, own_hammer, own_wedge, own_board,
               own_dumbbell, own_stool, own_t_beam, own_vase, own_kettlebell,
               cone, capsule, bracket, annulus]
repetitions: 2
policies: [actvh, random, random_free]
methods: [igr, hull]
long_exploration: {runs: []}
grasping:
  objects: ["own_cup"]
  repetitions: 1
