"""The ports between layers, with no implementation behind them.

* :mod:`iras.interfaces.cell`: :class:`CellInterface`, the commands a real robot cell accepts
  (the simulator implements it; a driver for a real PUMA 762 cell could);
* :mod:`iras.interfaces.errors`: the errors those commands raise;
* :mod:`iras.interfaces.sensor`: :class:`PartDetection` and the :class:`Sensor` protocol
  (vision and the simulator's truth sensor implement it);
* :mod:`iras.interfaces.camera`: scene objects, camera models, renderers and the training
  studio that vision training works through (the simulator's cameras implement them).

Execution imports these, never :mod:`iras.sim`.
"""
