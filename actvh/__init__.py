"""Act-VH: active visuo-haptic object shape completion, reproduced in simulation.

Frames and units used throughout the package:

* world / simulator: metres, z up, table top at z = 0 (see :mod:`actvh.sim`);
* object mesh ("real size"): metres, the frame the mesh file comes in;
* network: normalised coordinates in [-1, 1] (mesh centred on its bounding-box
  centre, longest side spanning 2), see :mod:`actvh.data.dataset`.
"""

__version__ = "0.1.0"
