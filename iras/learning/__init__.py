"""Learning assembly goals from a demonstration (the DataGlove of Sec. I and VII, the paper's [32]).

One concept per module, none imported here (so that importing one does not load the others):

- :mod:`iras.learning.demo_format`: the ``iras-demo/1`` format (glove + wrist tracker + the
  located scene), ``validate`` and ``write``;
- :mod:`iras.learning.synthetic`: demonstrations of a scenario's goal by a simulated human hand
  (the only module here that uses the simulator and the harness: a contract);
- :mod:`iras.learning.segment`: reach, grasp, transport, release from flexion and motion;
- :mod:`iras.learning.learner`: the goal from the demonstration and the cell database alone;
- :mod:`iras.learning.goal_term`: goal terms as text, read, compared, goal files.

See ``docs/learning.md``.
"""
