# Four objects outside YCB (issue "Make touches count": the targets on objects of your own), made by
# make_objects.py: Act-VH and random touches, 3 repetitions, IGR and the hull, on top of config/config.yaml.
custom_objects: {cone: data/cone.stl, capsule: data/capsule.stl, bracket: data/bracket.stl, annulus: data/annulus.stl}
test_objects: [cone, capsule, bracket, annulus]
policies: [actvh, random]
repetitions: 3
methods: [igr, hull]
long_exploration: {runs: []}
grasping: {objects: [cone], repetitions: 1}   # not run for results/metrics.csv
igr:
  pretrained: results/igr/model.pt   # the default study's model (the measurement's); or models/igr_default/model.pt
