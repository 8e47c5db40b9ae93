"""The simulated IRAS cell (issue 4, item 5): world state, the commands a real cell accepts,
throws, faults, the peg-in-hole contact model and the event log.

Modules: :mod:`~iras.interfaces.cell` (``CellInterface``, what the execution layer talks to),
:mod:`~iras.sim.cell` (``KinematicCell``, the simulator: a facade over the modules below),
:mod:`~iras.sim.state` (``SimState``, what the cell keeps), :mod:`~iras.sim.world`
(``WorldState``, the truth), :mod:`~iras.sim.arm`, :mod:`~iras.sim.gripper`,
:mod:`~iras.sim.fixtures`, :mod:`~iras.sim.throw` (the commands), :mod:`~iras.sim.mating`,
:mod:`~iras.sim.bumps`, :mod:`~iras.sim.table`, :mod:`~iras.sim.imaging`,
:mod:`~iras.sim.checks` (episode checks), :mod:`~iras.sim.meshes`,
:mod:`~iras.sim.faults` (``FaultRates``, ``parse_faults``), :mod:`~iras.interfaces.errors`,
:mod:`~iras.sim.events`, :mod:`~iras.sim.scene` (the contract with the camera renderers),
:mod:`~iras.sim.cameras`, :mod:`~iras.sim.studio`, :mod:`~iras.sim.contact`,
:mod:`~iras.sim.resting`, :mod:`~iras.sim.footprint`, :mod:`~iras.sim.tolerances`. Nothing is
imported here, so that importing one module does not load the others. See
``docs/simulator.md``.
"""
