$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the Act-VH workflow. Every key has a description and a default;
  unknown keys are errors, so that a typo stops the run before any job starts.
type: object
additionalProperties: false
properties:
  train_objects:
    description: Objects (YCB names or custom_objects keys) whose samples train the IGR shape prior.
    type: array
    items: {type: string}
    default: []
  test_objects:
    description: >
      Test runs: an object name, optionally '@' and a rotation label (e.g. '021_bleach_cleanser@y90').
      No training object may share a family (YCB three-digit number) with a test object.
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_.-]+(@[a-z0-9]+)?$"}
    default: []
  custom_objects:
    description: Your own objects, name -> mesh file (.stl, .obj or .ply) in metres, relative to the working directory.
    type: object
    additionalProperties: {type: string}
    propertyNames: {pattern: "^[A-Za-z0-9_.-]+$"}
    default: {}
  dataset:
    description: Dataset preparation (cleaning, normalisation, surface samples).
    type: object
    additionalProperties: false
    default: {}
    properties:
      samples_per_mesh:
        description: Surface points (with normals) sampled per mesh and rotation (protocol 100,000).
        type: integer
        minimum: 100
        default: 100000
      rotations:
        description: Rotation labels of the training samples (protocol: the 16 of actvh.rotations.TRAINING_ROTATIONS).
        type: array
        items: {type: string}
        minItems: 1
        default: [r0, x90, x180, x270, y90, y180, y270, z90, z180, z270, x90y90, x90z90, y90x90, y90z90, z90x90, z90y90]
      min_component_faces:
        description: Connected components with fewer faces than this are stray fragments and are dropped.
        type: integer
        minimum: 0
        default: 20
      seed:
        description: Base seed of the surface sampling (the object name and rotation are mixed in).
        type: integer
        default: 0
