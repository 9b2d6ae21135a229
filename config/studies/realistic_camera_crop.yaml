# After config/studies/realistic_camera_validation.yaml (2026-12-24): the same imperfect camera with the cloud
# stage's table crop (sim.cloud.table_crop_m 5 mm, about 3 sigma of the depth noise's vertical part at 1 m): the
# leaked table points behind the object's top edge, which the statistical outlier removal keeps, are dropped.
sim:
  cloud: {table_crop_m: 0.005}
